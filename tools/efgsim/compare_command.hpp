#pragma once
// `efgsim compare REF TEST`: image regression for users' CI. Exit 0 match, 1 differ, 2 error.
#include <string>

namespace efgsim {

struct CompareOptions {
  std::string ref, test;
  int threshold = 16;   // largest per-channel difference ignored (rasteriser noise) [0..255]
  long maxPixels = 16;  // differing pixels tolerated per image (docs/image-regression.md)
  std::string diffDir;  // write <name> diff images here (differing pixels marked red)
  bool json = false;
};

int runCompare(const CompareOptions& o);

}  // namespace efgsim
