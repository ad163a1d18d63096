// vibroheap — the executable: the whole command line is run_cli (cli.cpp).
#include "vibroheap/app/cli.hpp"

int main(int argc, char** argv) { return vibroheap::run_cli(argc, argv); }
