#pragma once
// `efgsim compare REF TEST`: image regression for users' CI. Exit 0 match, 1 differ, 2 error.
#include <string>

namespace efgsim {

struct CompareOptions {
  std::string ref, test;
  int threshold = 8;     // largest per-channel difference ignored (anti-aliasing noise) [0..255]
  long maxPixels = 0;    // differing pixels tolerated per image
  std::string diffDir;   // write <name> diff images here (differing pixels marked red)
  bool json = false;
};

int runCompare(const CompareOptions& o);

}  // namespace efgsim
