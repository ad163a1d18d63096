#pragma once
namespace vibroheap {
extern const char* const kVersion;  // project version, from CMake
extern const char* const kGitSha;   // checkout the binary was built from ("-dirty" if modified)
}  // namespace vibroheap
