// Messages print a user's double in its shortest round-trip form (engine/number_text.hpp):
// "T = 1 lies beyond t_end = 1" showed two different values alike, and a coordinate of 1e308
// was printed with 309 digits.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include <unistd.h>

#include "engine/number_text.hpp"
#include "tests/child_process.hpp"
#include "tests/test_support.hpp"
#include "tools/scene/scene_error.hpp"
#include "tools/scene/scene_loader.hpp"
#include "tools/study/case_run.hpp"
#include "tools/study/metric.hpp"

using namespace efgsim;

namespace {

// The message a scene with these overrides is refused with.
std::string refusal(const std::string& scene, const std::vector<std::string>& sets) {
  try {
    (void)loadScene(test::scenepath(scene), sets);
  } catch (const SceneError& e) {
    return e.what();
  }
  ADD_FAILURE() << "the scene was accepted";
  return "";
}

}  // namespace

// Any finite double (random bit patterns over all exponents, the extremes, neighbours of 1)
// reads back exactly, in at most 24 characters; so different values print differently.
TEST(NumberText, RoundTripTextReadsBackToTheSameDoubleAndIsShort) {
  std::mt19937_64 rng(19);
  std::vector<double> xs = {0.0,
                            -0.0,
                            1.0,
                            std::nextafter(1.0, 2.0),
                            std::nextafter(1.0, 0.0),
                            0.1 + 0.2,
                            1e308,
                            std::numeric_limits<double>::max(),
                            std::numeric_limits<double>::min(),
                            std::numeric_limits<double>::denorm_min(),
                            -std::numeric_limits<double>::min()};
  while (xs.size() < 20000) {
    const double x = std::bit_cast<double>(rng());
    if (std::isfinite(x)) xs.push_back(x);
  }
  for (double x : xs) {
    const std::string s = roundTrip(x);
    EXPECT_LE(s.size(), 24u) << s;
    EXPECT_EQ(std::bit_cast<std::uint64_t>(std::strtod(s.c_str(), nullptr)),
              std::bit_cast<std::uint64_t>(x))
        << s;
  }
  EXPECT_EQ(roundTrip(1e308), "1e+308");
  EXPECT_EQ(roundTrip(10.0), "10");
}

// A coordinate just past the end of the beam (L = 10) is told apart from L, and a huge one is
// not spelt out.
TEST(NumberText, SceneErrorsPrintTheUsersNumberInShortestForm) {
  std::string m = refusal("flying_spaghetti.toml", {"load.0.at=10.0000001"});
  EXPECT_NE(m.find("material coordinate 10.0000001 lies outside the beam [0, 10]"),
            std::string::npos)
      << m;
  m = refusal("flying_spaghetti.toml", {"load.0.at=1e308"});
  EXPECT_NE(m.find("material coordinate 1e+308 lies"), std::string::npos) << m;
  EXPECT_LT(m.size(), 200u) << m;
}

// A study metric at T just past t_end says so with two values that differ.
TEST(NumberText, MetricBeyondTheEndPrintsBothTimesApart) {
  const Scene fs = loadScene(test::scenepath("flying_spaghetti.toml"), {"solver.t_end=1"});
  try {
    (void)runCase(fs, {Metric::parse("spaghetti.end.x@1.0000001")});
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("T = 1.0000001 lies beyond t_end = 1"), std::string::npos)
        << e.what();
  }
}

// The same for `efgsim inspect`'s until, whose T is compared with t_end.
TEST(NumberText, InspectUntilBeyondTheEndPrintsBothTimesApart) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("efgsim-number-" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "until.inspect") << "until 1.0000001\n";
  const test::Child c =
      test::start({EFGSIM_BINARY, "inspect", test::scenepath("flying_spaghetti.toml"), "--set",
                   "solver.t_end=1", "--script", (dir / "until.inspect").string()},
                  dir / "log");
  const test::Ended e = test::wait(c);
  EXPECT_TRUE(e.exited && e.status == 2) << e.output;
  EXPECT_NE(e.output.find("until: T = 1.0000001 lies beyond t_end = 1 "), std::string::npos)
      << e.output;
  fs::remove_all(dir);
}
