#include "tools/efgsim/compare_command.hpp"

#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <stdexcept>
#include <system_error>

#include "io/output_path.hpp"
#include "render/offscreen_gl.hpp"
#include "render/png_read.hpp"
#include "tools/common/exit_status.hpp"
#include "tools/common/interrupt.hpp"
#include "tools/common/output_files.hpp"

namespace efgsim {
namespace fs = std::filesystem;

namespace {

constexpr int kExitDiffer = kExitOutput;  // the images differ (or a diff was not written)

// A missing, unreadable or mismatched image (exit 2); output problems are OutputError (exit 1).
// Its message is "PATH: what", as that of InputError (tools/common/input_error.hpp), but not
// escaped (as before).
struct ImageInputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Pair {
  fs::path ref, test;
  bool operator<(const Pair& o) const { return ref < o.ref; }
};

struct Result {
  std::string name;
  long differing = 0;
  int maxDiff = 0;
  bool match = false;
};

// A message on stderr; never throws (fmt::print does when stderr cannot be written either).
void complain(const char* what) noexcept {
  std::fprintf(stderr, "efgsim compare: %s\n", what);
}

// Every filesystem call here takes an error_code: none may throw (docs/reliability.md).
fs::file_type typeOf(const fs::path& p) {
  std::error_code ec;
  const fs::file_status s = fs::status(p, ec);
  if (s.type() == fs::file_type::not_found) return s.type();
  if (ec) throw ImageInputError(p.string() + ": " + ec.message());
  return s.type();
}

std::vector<Pair> directoryPairs(const CompareOptions& o) {
  std::vector<Pair> pairs;
  std::error_code ec;
  for (fs::directory_iterator it(o.ref, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".png")
      pairs.push_back({it->path(), fs::path(o.test) / it->path().filename()});
  if (ec) throw ImageInputError(o.ref + ": cannot list the directory: " + ec.message());
  if (pairs.empty()) throw ImageInputError(o.ref + ": no PNG files");
  std::sort(pairs.begin(), pairs.end());
  for (const Pair& p : pairs)
    if (typeOf(p.test) == fs::file_type::not_found)
      throw ImageInputError(p.test.string() + ": missing (it is in " + o.ref + ")");
  return pairs;
}

std::vector<Pair> inputPairs(const CompareOptions& o) {
  const fs::file_type ref = typeOf(o.ref), test = typeOf(o.test);
  for (const auto& [path, type] : {std::pair{o.ref, ref}, std::pair{o.test, test}})
    if (type == fs::file_type::not_found)
      throw ImageInputError(path + ": no such file or directory");
  if (ref == fs::file_type::directory) {
    if (test != fs::file_type::directory)
      throw ImageInputError(o.test + ": expected a directory like " + o.ref);
    return directoryPairs(o);
  }
  if (test == fs::file_type::directory)
    throw ImageInputError(o.test + ": a directory, but " + o.ref + " is a file");
  return {{o.ref, o.test}};
}

// The absolute path with every existing symbolic link, `.` and `..` resolved.
fs::path resolved(const fs::path& p, const std::string& what) {
  std::error_code ec;
  fs::path r = fs::absolute(p, ec);
  if (!ec) r = fs::weakly_canonical(r, ec);
  if (ec) throw OutputError(what + ": cannot resolve '" + p.string() + "': " + ec.message());
  if (!r.has_filename() && r.has_relative_path()) r = r.parent_path();  // "a/b/.." is "a/"
  return r;
}

// The diff directory, resolved, after checking that no diff image would land on an input: it
// must not be (or hold) an input, nor may a diff's name there reach an input file (a symbolic
// link to it, a hard link). REF and TEST may be the same directory; the diff is then neither.
fs::path checkedDiffDir(const std::string& dir, const std::vector<Pair>& pairs) {
  const std::string opt = "--diff '" + dir + "'";
  const fs::path d = resolved(dir, opt);
  std::set<fs::path> files, dirs;  // the inputs as named and as resolved, and their directories
  for (const Pair& p : pairs)
    for (const fs::path& in : {p.ref, p.test}) {
      const fs::path named =
          resolved(in.parent_path().empty() ? "." : in.parent_path(), opt) / in.filename();
      for (const fs::path& f : {named, resolved(in, opt)}) {
        files.insert(f);
        dirs.insert(f.parent_path());
      }
    }
  if (files.count(d) || dirs.count(d))
    throw OutputError(opt + ": is " + (files.count(d) ? "an input" : "a directory of the inputs") +
                      " (" + d.string() + "): the diff images would replace the inputs");
  std::set<std::pair<dev_t, ino_t>> inodes;
  for (const Pair& p : pairs)
    for (const fs::path& in : {p.ref, p.test})
      if (struct stat st{}; ::stat(in.c_str(), &st) == 0) inodes.emplace(st.st_dev, st.st_ino);
  for (const Pair& p : pairs) {
    const fs::path target = d / p.test.filename();
    struct stat st {};
    if (files.count(target) ||
        (::stat(target.c_str(), &st) == 0 && inodes.count({st.st_dev, st.st_ino})))
      throw OutputError(opt + ": " + target.string() + " is an input");
  }
  return d;
}

// Diff images, all or none: each is written by writePng under a temporary name in the
// directory and renamed when every comparison is done. Until commit() the destructor removes
// the temporaries and the directories this run created.
class DiffOutput {
 public:
  // `dir` resolved (checkedDiffDir), `option` as given, for the messages.
  DiffOutput(fs::path dir, std::string option) : dir_(std::move(dir)), opt_(std::move(option)) {}
  ~DiffOutput();
  DiffOutput(const DiffOutput&) = delete;
  DiffOutput& operator=(const DiffOutput&) = delete;
  void create();
  void add(const std::string& name, const render::Image& diff);
  void commit();

 private:
  fs::path dir_;
  std::string opt_;
  std::vector<fs::path> created_;  // outermost first
  std::optional<StagedOutput> staged_;
  int count_ = 0;
};

DiffOutput::~DiffOutput() {
  staged_.reset();  // removes uncommitted temporaries
  std::error_code ec;
  for (auto it = created_.rbegin(); it != created_.rend(); ++it) fs::remove(*it, ec);  // if empty
}

void DiffOutput::create() {
  // A dangling symlink: its final target is the directory to create (io/output_path.hpp).
  std::error_code lec;
  if (fs::is_symlink(fs::symlink_status(dir_, lec)) && !fs::exists(dir_, lec)) {
    try {
      dir_ = io::outputTarget(dir_);
    } catch (const OutputError& e) {
      throw OutputError(opt_ + ": " + e.what());
    }
  }
  std::vector<fs::path> missing;
  for (fs::path p = dir_;; p = p.parent_path()) {
    std::error_code ec;
    const fs::file_status s = fs::symlink_status(p, ec);
    if (s.type() == fs::file_type::directory) break;
    if (s.type() == fs::file_type::symlink && fs::is_directory(p, ec)) break;  // used as is
    if (s.type() != fs::file_type::not_found)
      throw OutputError(opt_ + ": " + p.string() +
                        (ec ? ": " + ec.message() : std::string(" exists and is not a directory")));
    missing.push_back(p);
    if (p == p.parent_path()) break;
  }
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
    std::error_code ec;
    fs::create_directory(*it, ec);
    if (ec) throw OutputError(opt_ + ": cannot create " + it->string() + ": " + ec.message());
    created_.push_back(*it);
  }
  staged_.emplace(dir_);
}

void DiffOutput::add(const std::string& name, const render::Image& diff) {
  // A short temporary name: the image's own name may already be as long as a name can be.
  // It goes beside the final file, which the one rule for outputs gives (io/output_path.hpp:
  // a symlink's target; a directory, FIFO or device there is refused).
  fs::path target;
  try {
    target = io::outputTarget(dir_ / name);
  } catch (const OutputError& e) {
    throw OutputError(opt_ + ": " + e.what());
  }
  const fs::path tmp = target.parent_path() / (".efgsim-diff-" + std::to_string(::getpid()) + "-" +
                                               std::to_string(count_++) + ".png");
  try {
    render::writePngTopDown(tmp, diff);
  } catch (const render::RenderError& e) {
    throw OutputError(opt_ + ": the diff of " + name + ": " + e.what());
  }
  staged_->adopt(tmp, name);
}

void DiffOutput::commit() {
  staged_->commit();
  created_.clear();
}

Result compareOne(const Pair& pair, const CompareOptions& o, DiffOutput* diffs) {
  const render::Image ra = render::readPng(pair.ref), rb = render::readPng(pair.test);
  if (ra.width != rb.width || ra.height != rb.height)
    throw ImageInputError(fmt::format("{}: size {}x{} differs from {}: {}x{}", pair.test.string(),
                                      rb.width, rb.height, pair.ref.string(), ra.width, ra.height));
  Result r;
  r.name = pair.test.filename().string();
  render::Image diff = ra;
  for (std::size_t p = 0; p < ra.rgba.size(); p += 4) {
    int d = 0;
    for (int c = 0; c < 4; ++c)
      d = std::max(d, std::abs(int(ra.rgba[p + c]) - int(rb.rgba[p + c])));
    r.maxDiff = std::max(r.maxDiff, d);
    const bool differs = d > o.threshold;
    r.differing += differs;
    // The diff image: the reference faded, differing pixels in red.
    for (int c = 0; c < 3; ++c)
      diff.rgba[p + c] = static_cast<std::uint8_t>(192 + ra.rgba[p + c] / 4);
    if (differs) {
      diff.rgba[p] = 255;
      diff.rgba[p + 1] = diff.rgba[p + 2] = 0;
    }
    diff.rgba[p + 3] = 255;
  }
  r.match = r.differing <= o.maxPixels;
  if (diffs) diffs->add(r.name, diff);
  return r;
}

void report(const std::vector<Result>& results, const CompareOptions& o) {
  if (!o.json) {
    for (const Result& r : results)
      fmt::print("{} {}: {} pixels differ by more than {} (largest difference {})\n",
                 r.match ? "match " : "DIFFER", r.name, r.differing, o.threshold, r.maxDiff);
    return;
  }
  nlohmann::json j = nlohmann::json::array();
  for (const Result& r : results)
    j.push_back({{"image", r.name},
                 {"match", r.match},
                 {"differing_pixels", r.differing},
                 {"max_channel_difference", r.maxDiff},
                 {"threshold", o.threshold}});
  // A file name need not be UTF-8: replaced, not an exception.
  fmt::print("{}\n", j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

// Compares every pair; the diff images appear only if all of them could be compared.
int compareAll(const CompareOptions& o) {
  const std::vector<Pair> pairs = inputPairs(o);
  std::optional<DeferInterrupts> defer;  // a Ctrl-C stops at the next image, no diff written
  std::optional<DiffOutput> diffs;       // destroyed first: its clean-up is not interrupted
  if (!o.diffDir.empty()) {
    defer.emplace();
    diffs.emplace(checkedDiffDir(o.diffDir, pairs), "--diff '" + o.diffDir + "'");
    diffs->create();
  }
  std::vector<Result> results;
  for (const Pair& p : pairs) {
    results.push_back(compareOne(p, o, diffs ? &*diffs : nullptr));
    if (interrupted()) {
      complain("interrupted; no diff image was written");
      return kExitInterrupted;
    }
  }
  if (diffs) diffs->commit();
  try {  // the verdict is an output too: fmt::print throws when stdout cannot take it
    report(results, o);
    if (std::fflush(stdout) != 0 || std::ferror(stdout))
      throw std::system_error(errno, std::generic_category());
  } catch (const std::system_error& e) {
    throw OutputError(std::string("cannot write the report to standard output: ") + e.what());
  }
  const bool all =
      std::all_of(results.begin(), results.end(), [](const Result& r) { return r.match; });
  return all ? kExitDone : kExitDiffer;
}

}  // namespace

int runCompare(const CompareOptions& o) {
  try {
    return compareAll(o);
  } catch (const ImageInputError& e) {
    complain(e.what());
  } catch (const render::RenderError& e) {  // readPng: an unreadable input
    complain(e.what());
  } catch (const std::bad_alloc&) {
    complain("out of memory reading the images");
  } catch (const OutputError& e) {
    complain(e.what());
    return kExitOutput;
  }
  return kExitInput;
}

}  // namespace efgsim
