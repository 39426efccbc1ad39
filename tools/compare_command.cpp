#include "tools/compare_command.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "io/output_path.hpp"
#include "render/offscreen_gl.hpp"
#include "render/png_read.hpp"

namespace efgsim {
namespace fs = std::filesystem;

namespace {

struct Result {
  std::string name;
  long differing = 0;
  int maxDiff = 0;
  bool match = false;
};

Result compareOne(const fs::path& a, const fs::path& b, const CompareOptions& o) {
  const render::Image ra = render::readPng(a), rb = render::readPng(b);
  if (ra.width != rb.width || ra.height != rb.height)
    throw render::RenderError(fmt::format("{}: size {}x{} differs from {}: {}x{}", b.string(), rb.width,
                                          rb.height, a.string(), ra.width, ra.height));
  Result r;
  r.name = b.filename().string();
  render::Image diff = ra;
  for (std::size_t p = 0; p < ra.rgba.size(); p += 4) {
    int d = 0;
    for (int c = 0; c < 4; ++c) d = std::max(d, std::abs(int(ra.rgba[p + c]) - int(rb.rgba[p + c])));
    r.maxDiff = std::max(r.maxDiff, d);
    const bool differs = d > o.threshold;
    r.differing += differs;
    // The diff image: the reference faded, differing pixels in red.
    for (int c = 0; c < 3; ++c) diff.rgba[p + c] = static_cast<std::uint8_t>(192 + ra.rgba[p + c] / 4);
    if (differs) {
      diff.rgba[p] = 255;
      diff.rgba[p + 1] = diff.rgba[p + 2] = 0;
    }
    diff.rgba[p + 3] = 255;
  }
  r.match = r.differing <= o.maxPixels;
  if (!o.diffDir.empty()) {
    try {  // a directory or a symlink to one (io/output_path), not a file or FIFO
      io::prepareDirectory(o.diffDir);
    } catch (const OutputError& e) {
      throw render::RenderError(e.what());
    }
    render::writePngTopDown(fs::path(o.diffDir) / r.name, diff);
  }
  return r;
}

}  // namespace

int runCompare(const CompareOptions& o) {
  try {
    std::vector<std::pair<fs::path, fs::path>> pairs;
    if (fs::is_directory(o.ref)) {
      if (!fs::is_directory(o.test))
        throw render::RenderError(o.test + ": expected a directory like " + o.ref);
      for (const auto& e : fs::directory_iterator(o.ref))
        if (e.path().extension() == ".png") {
          const fs::path t = fs::path(o.test) / e.path().filename();
          if (!fs::exists(t)) throw render::RenderError(t.string() + ": missing (it is in " + o.ref + ")");
          pairs.emplace_back(e.path(), t);
        }
      std::sort(pairs.begin(), pairs.end());
      if (pairs.empty()) throw render::RenderError(o.ref + ": no PNG files");
    } else {
      for (const auto& f : {o.ref, o.test})
        if (!fs::exists(f)) throw render::RenderError(f + ": no such file");
      pairs.emplace_back(o.ref, o.test);
    }
    bool all = true;
    nlohmann::json j = nlohmann::json::array();
    for (const auto& [a, b] : pairs) {
      const Result r = compareOne(a, b, o);
      all = all && r.match;
      if (o.json)
        j.push_back({{"image", r.name}, {"match", r.match}, {"differing_pixels", r.differing},
                     {"max_channel_difference", r.maxDiff}, {"threshold", o.threshold}});
      else
        fmt::print("{} {}: {} pixels differ by more than {} (largest difference {})\n",
                   r.match ? "match " : "DIFFER", r.name, r.differing, o.threshold, r.maxDiff);
    }
    if (o.json) fmt::print("{}\n", j.dump());
    return all ? 0 : 1;
  } catch (const render::RenderError& e) {
    fmt::print(stderr, "efgsim compare: {}\n", e.what());
    return 2;
  }
}

}  // namespace efgsim
