// `efgsim compare` on hostile paths and files (docs/reliability.md): a diff directory on the
// inputs, paths the file system refuses, damaged or special inputs, every PNG layout. Each
// ends with a located message and exit 1 (an output) or 2 (an input), and a failed compare
// writes nothing. The exit-code basics are Cli.CompareExitCodes (tests/cli_test.cpp).
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>

#include "tests/child_process.hpp"
#include "tests/png_fixtures.hpp"

namespace fs = std::filesystem;
using efgsim::test::Ended;
using namespace efgsim::test;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("efgsim-compare-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// efgsim compare ARGS..., killed if it has not ended after 20 s (a blocked open); `limitKiB`
// > 0 is a file-size limit (ulimit -f).
Ended compare(const std::vector<std::string>& args, const fs::path& log, long limitKiB = 0) {
  std::vector<std::string> argv{EFGSIM_BINARY, "compare"};
  argv.insert(argv.end(), args.begin(), args.end());
  const Child c = start(argv, log, limitKiB);
  const auto t0 = std::chrono::steady_clock::now();
  waitFor(c, [&] { return std::chrono::steady_clock::now() - t0 > std::chrono::seconds(20); });
  if (alive(c)) ::kill(c.pid, SIGKILL);
  return wait(c);
}

// Every file, directory and link under `root` (not followed), with its content's hash or target.
std::map<std::string, std::string> snapshot(const fs::path& root) {
  std::map<std::string, std::string> s;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
       ++it) {
    const std::string rel = it->path().lexically_relative(root).string();
    if (it->is_symlink()) {
      s[rel] = "-> " + fs::read_symlink(it->path()).string();
    } else if (it->is_regular_file()) {
      std::ifstream in(it->path(), std::ios::binary);
      const std::string content{std::istreambuf_iterator<char>(in), {}};
      s[rel] = std::to_string(content.size()) + " bytes, hash " +
               std::to_string(std::hash<std::string>{}(content));
    } else {
      s[rel] = "(dir)";
    }
  }
  return s;
}

// REF with a.png and b.png, TEST with the same a.png and a b.png that differs in one pixel.
void writeInputs(const fs::path& ref, const fs::path& test) {
  fs::create_directories(ref);
  fs::create_directories(test);
  const efgsim::render::Image a = colourWithAlpha(), b = opaque(colourWithAlpha());
  efgsim::render::Image b2 = b;
  b2.rgba[0] = 200;
  writeTestPng(ref / "a.png", a, {});
  writeTestPng(ref / "b.png", b, {});
  writeTestPng(test / "a.png", a, {});
  writeTestPng(test / "b.png", b2, {});
}

void expectEnded(const Ended& e, int status, const std::string& needle, const std::string& what) {
  EXPECT_TRUE(e.exited) << what << ": signal " << e.signal << "\n" << e.output;
  EXPECT_EQ(e.status, status) << what << "\n" << e.output;
  EXPECT_NE(e.output.find(needle), std::string::npos) << what << ": no '" << needle << "' in\n"
                                                      << e.output;
}

}  // namespace

// A diff directory that is an input's directory or an input itself, however it is spelled
// (`..`, `.`, a symbolic link, REF = TEST), or that holds a hard link to an input under a diff's
// name, is refused: the diffs had replaced the references.
// A diff directory inside an input directory that replaces nothing is fine.
TEST(Compare, DiffDirectoryOnTheInputsIsRefusedAndNothingChanges) {
  const fs::path dir = scratch("ondiff"), r = dir / "ref", t = dir / "test",
                 log = dir / "../cmp-ondiff.log";
  writeInputs(r, t);
  fs::create_directory_symlink(r, dir / "link");
  fs::create_directory(dir / "elsewhere");
  fs::create_symlink(r / "a.png", dir / "elsewhere" / "a.png");
  fs::create_directory(dir / "hard");
  fs::create_hard_link(r / "b.png", dir / "hard" / "b.png");
  const std::map<std::string, std::string> before = snapshot(dir);
  const std::string R = r.string(), T = t.string();
  const std::vector<std::vector<std::string>> refused{
      {R, T, "--diff", R},
      {R, T, "--diff", T},
      {R, R, "--diff", R},
      {R, T, "--diff", R + "/sub/.."},
      {R, T, "--diff", R + "/./"},
      {R, T, "--diff", (dir / "link").string()},
      {R, T, "--diff", (dir / "link" / ".." / "ref").string()},
      {R + "/a.png", T + "/b.png", "--diff", R},
      {R + "/a.png", T + "/a.png", "--diff", T},
      {R + "/a.png", R + "/a.png", "--diff", R + "/a.png"},
      {(dir / "elsewhere" / "a.png").string(), T + "/a.png", "--diff", R},
      {R, T, "--diff", (dir / "hard").string()},
  };
  for (const auto& args : refused) {
    const std::string what = args[0] + " " + args[1] + " --diff " + args[3];
    expectEnded(compare(args, log), 1, "--diff '" + args[3] + "'", what);
    EXPECT_EQ(snapshot(dir), before) << what;
  }
  expectEnded(compare({R, R, "--diff", (dir / "out").string()}, log), 0, "match  b.png",
              "REF = TEST");
  EXPECT_TRUE(fs::is_regular_file(dir / "out" / "b.png"));
  expectEnded(compare({R, T, "--max-pixels", "0", "--diff", R + "/diffs"}, log), 1, "DIFFER b.png",
              "inside REF");
  EXPECT_TRUE(fs::is_regular_file(r / "diffs" / "a.png"));
  fs::remove_all(dir / "out");
  fs::remove_all(r / "diffs");
  EXPECT_EQ(snapshot(dir), before);
  fs::remove_all(dir);
  fs::remove(log);
}

// What the file system refuses (a file where the diff directory goes, /proc, a name longer than
// 255 bytes, a path through a file) is a message naming the option or file, not SIGABRT from an
// uncaught std::filesystem_error; exit 1 for the diff directory, 2 for an input.
TEST(Compare, FileSystemErrorsAreLocatedMessages) {
  const fs::path dir = scratch("fserr"), r = dir / "ref", t = dir / "test",
                 log = dir / "../cmp-fserr.log";
  writeInputs(r, t);
  std::ofstream(dir / "file").close();
  const std::string R = r.string(), T = t.string(), A = R + "/a.png", longName(300, 'n');
  const std::map<std::string, std::string> before = snapshot(dir);
  for (const std::string& d : {(dir / "file").string(), std::string("/proc/self/x"),
                               (dir / longName).string(), (dir / "file" / "x").string()}) {
    expectEnded(compare({R, T, "--diff", d}, log), 1, "--diff '" + d + "'", d);
    expectEnded(compare({A, A, "--diff", d}, log), 1, "--diff '" + d + "'", d);
  }
  for (const std::string& in :
       {(dir / longName).string(), A + "/x", (dir / longName / "a.png").string()}) {
    expectEnded(compare({in, A}, log), 2, in, in);
    expectEnded(compare({A, in}, log), 2, in, in);
  }
  fs::copy_file(r / "a.png", r / "c.png");
  fs::create_symlink(dir / "nowhere.png", t / "c.png");
  expectEnded(compare({R, T}, log), 2, (t / "c.png").string() + ": missing", "dangling link");
  fs::remove(t / "c.png");
  fs::remove(r / "c.png");
  EXPECT_EQ(snapshot(dir), before);
  fs::remove_all(dir);
  fs::remove(log);
}

// A compare that fails writes no diff at all: not the diffs of the images before a damaged one,
// nor the directories it would have created; a diff that cannot be placed (its name is taken by
// a directory or a link) takes the others with it, and leaves no temporary.
TEST(Compare, FailedCompareWritesNoDiff) {
  const fs::path dir = scratch("nodiff"), r = dir / "ref", t = dir / "test",
                 log = dir / "../cmp-nodiff.log";
  writeInputs(r, t);
  const fs::path out = dir / "out" / "x" / "y";
  fs::copy(t, dir / "cut");
  fs::resize_file(dir / "cut" / "b.png", fs::file_size(dir / "cut" / "b.png") / 2);
  expectEnded(compare({r.string(), (dir / "cut").string(), "--diff", out.string()}, log), 2,
              (dir / "cut" / "b.png").string(), "truncated b.png");
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::copy(t, dir / "small");
  writeTestPng(dir / "small" / "b.png", efgsim::render::Image{5, 7, colourWithAlpha().rgba}, {});
  expectEnded(compare({r.string(), (dir / "small").string(), "--diff", out.string()}, log), 2,
              "size 5x7 differs", "size mismatch");
  EXPECT_FALSE(fs::exists(dir / "out"));
  // b.png's diff (64 x 64 of noise) is over the file-size limit, a.png's is not.
  efgsim::render::Image noise{64, 64, {}};
  for (int k = 0; k < 64 * 64 * 4; ++k) noise.rgba.push_back(std::uint8_t(k * 2654435761u >> 24));
  fs::copy(r, dir / "noise");
  writeTestPng(dir / "noise" / "b.png", noise, {});
  expectEnded(
      compare({(dir / "noise").string(), (dir / "noise").string(), "--diff", out.string()}, log, 1),
      1, "--diff '" + out.string() + "'", "file-size limit");
  EXPECT_FALSE(fs::exists(dir / "out"));
  const fs::path taken = dir / "taken";
  fs::create_directories(taken / "b.png");
  expectEnded(compare({r.string(), t.string(), "--diff", taken.string()}, log), 1,
              (taken / "b.png").string(), "b.png is a directory");
  fs::remove(taken / "b.png");
  // A link to a FIFO: the FIFO would be replaced (io/output_path.hpp), so the diffs are refused.
  ASSERT_EQ(::mkfifo((dir / "victim").c_str(), 0600), 0);
  fs::create_symlink(dir / "victim", taken / "b.png");
  expectEnded(compare({r.string(), t.string(), "--diff", taken.string()}, log), 1,
              (dir / "victim").string(), "b.png links to a FIFO");
  EXPECT_TRUE(fs::is_fifo(dir / "victim"));
  EXPECT_EQ(snapshot(taken),
            (std::map<std::string, std::string>{{"b.png", "-> " + (dir / "victim").string()}}));
  fs::remove_all(dir);
  fs::remove(log);
}

// A FIFO or a device as an input is refused at once (opening a FIFO had blocked for ever), and
// so is a directory named like a PNG in a directory compare.
TEST(Compare, InputThatIsNotARegularFileIsRefused) {
  const fs::path dir = scratch("special"), log = dir / "../cmp-special.log";
  writeInputs(dir / "ref", dir / "test");
  const std::string A = (dir / "ref" / "a.png").string(), fifo = (dir / "fifo.png").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const std::string& in : {fifo, std::string("/dev/zero"), std::string("/dev/null")}) {
    expectEnded(compare({A, in}, log), 2, in + ": not a regular file", in);
    expectEnded(compare({in, A}, log), 2, in + ": not a regular file", in);
  }
  fs::create_directory(dir / "ref" / "c.png");
  fs::create_directory(dir / "test" / "c.png");
  expectEnded(compare({(dir / "ref").string(), (dir / "test").string()}, log), 2,
              "c.png: not a regular file", "directory c.png");
  fs::remove_all(dir);
  fs::remove(log);
}

// Identical pixels in every PNG layout (16-bit, gray, palette, gAMA 1.0, sRGB, iCCP, Adam7, and
// 16-bit values that differ only in the low byte) match their 8-bit RGBA twin exactly; the
// simplified libpng reader had said DIFFER for the 16-bit and gAMA 1.0 files.
TEST(Compare, EveryLayoutOfTheSamePixelsMatches) {
  const fs::path dir = scratch("layouts"), r = dir / "ref", t = dir / "test",
                 log = dir / "../cmp-layouts.log";
  fs::create_directories(r);
  fs::create_directories(t);
  int files = 0;
  for (const efgsim::render::Image& im :
       {colourWithAlpha(), opaque(colourWithAlpha()), grayWithAlpha(), opaque(grayWithAlpha()),
        blackAndWhite()}) {
    std::vector<PngFormat> formats = formatsFor(im);
    formats.push_back({6, 16, true, ColourChunk::Gamma1, 0});
    formats.push_back({6, 16, false, ColourChunk::None, 255});
    for (const PngFormat& f : formats) {
      const std::string name = std::to_string(files++) + "_" + f.name() + ".png";
      writeTestPng(r / name, im, {});
      writeTestPng(t / name, im, f);
    }
  }
  const Ended e = compare({r.string(), t.string(), "--threshold", "0", "--max-pixels", "0"}, log);
  expectEnded(e, 0, "match", "every layout");
  EXPECT_EQ(e.output.find("DIFFER"), std::string::npos) << e.output;
  fs::remove_all(dir);
  fs::remove(log);
}

// A huge header (16384 x 16384, no pixels) is an input error at once, and a file name that is
// not UTF-8 is reported in --json (it had thrown nlohmann's type_error: SIGABRT).
TEST(Compare, HugeHeaderAndNonUtf8NamesAreHandled) {
  const fs::path dir = scratch("names"), log = dir / "../cmp-names.log";
  writeHeaderOnly(dir / "huge.png", 16384, 16384);
  const auto t0 = std::chrono::steady_clock::now();
  expectEnded(compare({(dir / "huge.png").string(), (dir / "huge.png").string()}, log), 2,
              (dir / "huge.png").string() + ": 16384x16384 pixels is larger", "huge header");
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(2));
  fs::create_directories(dir / "ref");
  writeTestPng(dir / "ref" / "\xff\xfe.png", colourWithAlpha(), {});
  const Ended e = compare({(dir / "ref").string(), (dir / "ref").string(), "--json"}, log);
  expectEnded(e, 0, "\"match\":true", "non-UTF-8 name");
  fs::remove_all(dir);
  fs::remove(log);
}

// The verdict is an output: standard output that cannot take it (here a file-size limit on it)
// is exit 1, not SIGABRT from fmt's exception, nor exit 0 with the lines lost.
TEST(Compare, ReportThatCannotBeWrittenIsAnOutputError) {
  const fs::path dir = scratch("report"), log = dir / "../cmp-report.log";
  for (int k = 0; k < 120; ++k)
    writeTestPng(dir / ("image_with_a_long_name_" + std::to_string(k) + ".png"), blackAndWhite(),
                 {});
  const Ended e = compare({dir.string(), dir.string()}, log, 1);
  EXPECT_TRUE(e.exited) << "signal " << e.signal;
  EXPECT_EQ(e.status, 1);
  EXPECT_LE(e.output.size(), 1024u);
  fs::remove_all(dir);
  fs::remove(log);
}
