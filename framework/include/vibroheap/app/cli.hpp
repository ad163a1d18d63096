#pragma once
// The `vibroheap` command line as a function: parses argv, runs the verb, returns the exit code
// (docs/errors.md). Installs the SIGINT/SIGTERM handlers itself.

namespace vibroheap {

int run_cli(int argc, char** argv);

}  // namespace vibroheap
