#!/usr/bin/python3
"""Exit 0 when every HDF5 dataset an XDMF file references exists with the dimensions it states, and
every hyperslab stays inside its dataset and selects what its DataItem declares.
usage: xdmf_check.py run.xdmf"""
import os
import sys
import xml.etree.ElementTree as ET

import h5py

path = sys.argv[1]
root = ET.parse(path).getroot()
problems, checked, frames = [], 0, 0
files = {}
for grid in root.iter('Grid'):
    if grid.get('GridType') == 'Uniform':
        frames += 1
        topology = grid.find('Topology')
        if topology.get('NumberOfElements') is None and topology.get('Dimensions') is None:
            problems.append(f"{grid.get('Name')}: a Topology without NumberOfElements or Dimensions")
        if grid.find('Time') is None:
            problems.append(f"{grid.get('Name')}: no Time")
inside_slabs = {id(item) for slab in root.iter('DataItem') if slab.get('ItemType') == 'HyperSlab' for item in slab}
for item in root.iter('DataItem'):  # plain references (coordinates, fields of one frame)
    if item.get('Format') != 'HDF' or id(item) in inside_slabs:
        continue
    h5, dataset = item.text.strip().split(':', 1)
    h5 = os.path.join(os.path.dirname(path), h5)
    f = files.setdefault(h5, h5py.File(h5, 'r'))
    checked += 1
    dims = [int(v) for v in item.get('Dimensions').split()]
    if dataset not in f:
        problems.append(f'{dataset}: missing from {h5}')
    elif list(f[dataset].shape) != dims:
        problems.append(f'{dataset}: XDMF says {dims}, the file has {list(f[dataset].shape)}')
for slab in root.iter('DataItem'):
    if slab.get('ItemType') != 'HyperSlab':
        continue
    select, source = list(slab)
    dims = [int(v) for v in source.get('Dimensions').split()]
    h5, dataset = source.text.strip().split(':', 1)
    h5 = os.path.join(os.path.dirname(path), h5)
    f = files.setdefault(h5, h5py.File(h5, 'r'))
    checked += 1
    if dataset not in f:
        problems.append(f'{dataset}: missing from {h5}')
        continue
    if list(f[dataset].shape) != dims:
        problems.append(f'{dataset}: XDMF says {dims}, the file has {list(f[dataset].shape)}')
        continue
    numbers = [int(v) for v in select.text.split()]
    k = len(dims)
    start, stride, count = numbers[:k], numbers[k:2 * k], numbers[2 * k:]
    for axis in range(k):
        if start[axis] + (count[axis] - 1) * stride[axis] >= dims[axis]:
            problems.append(f'{dataset}: hyperslab {numbers} leaves axis {axis} of {dims}')
    declared = [int(v) for v in slab.get('Dimensions').split()]
    selected = [c for c in count if c != 1] or [1]
    if declared != selected and not (declared == [count[1]] and count[1] == 1):
        problems.append(f'{dataset}: DataItem declares {declared}, the hyperslab selects {count}')
print('\n'.join(problems) if problems else f'ok: {frames} frames, {checked} references')
sys.exit(1 if problems or frames == 0 else 0)
