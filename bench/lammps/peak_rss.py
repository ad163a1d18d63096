#!/usr/bin/python3
"""Runs a command and prints its peak resident memory (the largest of its processes) in MB on
stderr, as "peak RSS N MB"; exits with the command's status.
usage: peak_rss.py CMD [ARG...]"""
import resource
import subprocess
import sys

status = subprocess.call(sys.argv[1:])
print(f"peak RSS {resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024:.1f} MB", file=sys.stderr)
sys.exit(status)
