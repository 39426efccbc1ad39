// `efgsim render -o NAME`: the format by NAME's extension (MP4, WebM, GIF; PNG frames in a
// directory; a ParaView series, read back by an XML reader of the test's own), what is refused
// before simulating, and frames at their exact times. Short runs at small sizes: the suite runs
// again under ASan. ffprobe is started with an argument vector.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>

#include "engine/simulator.hpp"
#include "tests/child_process.hpp"
#include "tests/test_support.hpp"
#include "tools/common/frame_capture.hpp"
#include "tools/scene/scene_loader.hpp"

namespace fs = std::filesystem;
using efgsim::test::Ended;

namespace {

fs::path freshDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("efgsim-formats-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Runs argv (argv[0] the program) with its output in dir/log.
Ended run(const std::vector<std::string>& argv, const fs::path& dir) {
  return efgsim::test::wait(efgsim::test::start(argv, dir / "log"));
}

// efgsim render of the translational joint over 0.2 s at 20 fps (frames at t = 0, 0.05, ..,
// 0.2) at 160x96, into `out`; `before` goes in front of efgsim (/usr/bin/env PATH=...).
Ended render(const fs::path& out, const fs::path& dir, std::vector<std::string> before = {}) {
  before.insert(
      before.end(),
      {EFGSIM_BINARY, "render", efgsim::test::scenepath("translational_joint.toml"), "--set",
       "solver.t_end=0.2", "--fps", "20", "--size", "160x96", "-o", out.string()});
  return run(before, dir);
}

std::vector<std::string> filesIn(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

struct Format {
  const char* extension;
  const char* formatName;  // ffprobe's format_name
  const char* codec;       // ffprobe's codec_name
};

class RenderFormats : public testing::TestWithParam<Format> {};

}  // namespace

// Each extension gets its container and codec, with every frame (t = 0 .. 0.2 at 20 fps: 5)
// at the requested size; nothing else is left beside the movie.
TEST_P(RenderFormats, ExtensionDecidesContainerCodecFramesAndSize) {
  const Format f = GetParam();
  const fs::path dir = freshDir(f.extension + 1), movie = dir / (std::string("m") + f.extension);
  const Ended e = render(movie, dir);
  ASSERT_TRUE(e.exited && e.status == 0) << e.output;
  const Ended p =
      run({"/usr/bin/ffprobe", "-v", "error", "-select_streams", "v:0", "-count_frames",
           "-show_entries", "format=format_name:stream=codec_name,width,height,nb_read_frames",
           "-of", "default=noprint_wrappers=1", movie.string()},
          dir);
  ASSERT_TRUE(p.exited && p.status == 0) << p.output;
  EXPECT_NE(p.output.find(std::string("codec_name=") + f.codec + "\n"), std::string::npos)
      << p.output;
  EXPECT_NE(p.output.find("width=160\nheight=96\n"), std::string::npos) << p.output;
  EXPECT_NE(p.output.find("nb_read_frames=5\n"), std::string::npos) << p.output;
  EXPECT_NE(p.output.find(std::string("format_name=") + f.formatName + "\n"), std::string::npos)
      << p.output;
  EXPECT_EQ(filesIn(dir), (std::vector<std::string>{"log", movie.filename().string()}));
  fs::remove_all(dir);
}

// The movie shows the frames: decoded, it matches the PNG frames of the same render to within
// the codec's loss, channel by channel (ffmpeg's psnr filter; at 160x96 MP4 and WebM reach
// 29.7-40 dB, GIF over 60). Swapping Cb and Cr in the conversion to yuv420p gave 22.8 dB in
// blue, upside-down frames less still.
TEST_P(RenderFormats, DecodedMovieMatchesThePngFrames) {
  const Format f = GetParam();
  const fs::path dir = freshDir(std::string("psnr-") + (f.extension + 1));
  const fs::path movie = dir / (std::string("m") + f.extension), frames = dir / "frames";
  ASSERT_TRUE(render(movie, dir).status == 0);
  const Ended e = render(frames, dir);
  ASSERT_TRUE(e.exited && e.status == 0) << e.output;
  const Ended p = run({"/usr/bin/ffmpeg", "-nostdin", "-hide_banner", "-i", movie.string(),
                       "-framerate", "20", "-i", (frames / "frame_%06d.png").string(), "-lavfi",
                       "[0:v]format=rgb24[a];[1:v]format=rgb24[b];[a][b]psnr", "-f", "null", "-"},
                      dir);
  ASSERT_TRUE(p.exited && p.status == 0) << p.output;
  const std::size_t at = p.output.find("PSNR r:");
  ASSERT_NE(at, std::string::npos) << p.output;
  double r = 0, g = 0, b = 0;
  ASSERT_EQ(std::sscanf(p.output.c_str() + at, "PSNR r:%lf g:%lf b:%lf", &r, &g, &b), 3)
      << p.output;
  EXPECT_GT(r, 27.0) << p.output.substr(at);
  EXPECT_GT(g, 27.0) << p.output.substr(at);
  EXPECT_GT(b, 27.0) << p.output.substr(at);
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Movies, RenderFormats,
                         testing::Values(Format{".mp4", "mov,mp4,m4a,3gp,3g2,mj2", "h264"},
                                         Format{".webm", "matroska,webm", "vp9"},
                                         Format{".gif", "gif", "gif"}),
                         [](const auto& p) { return std::string(p.param.extension + 1); });

// An extension efgsim does not write is refused before anything is simulated or created:
// exit 2, the option and its value named, what is written listed (before, each was a
// directory of PNG frames, after 20 s of simulated motion).
TEST(RenderFormatsRefusal, ExtensionNotWrittenIsRefusedBeforeSimulating) {
  const fs::path dir = freshDir("refused");
  for (const std::string name : {"m.avi", "m.mkv", "m.png", "sub/m.MOV"}) {
    const Ended e =
        run({EFGSIM_BINARY, "render", efgsim::test::scenepath("translational_joint.toml"), "--set",
             "solver.t_end=20", "--fps", "1", "-o", (dir / name).string()},
            dir);
    EXPECT_TRUE(e.exited && e.status == 2) << name << ": " << e.output;
    EXPECT_NE(e.output.find("-o " + (dir / name).string() + ": efgsim does not write"),
              std::string::npos)
        << e.output;
    EXPECT_NE(e.output.find(".mp4 (H.264), .webm (VP9), .gif, .pvd (ParaView), or a directory of "
                            "PNG frames"),
              std::string::npos)
        << e.output;
    EXPECT_EQ(filesIn(dir), std::vector<std::string>{"log"}) << name;
  }
  fs::remove_all(dir);
}

// An ffmpeg without the format's encoder (asked once: ffmpeg -encoders) is refused before
// simulating, naming the encoder; a format whose encoder it has is written.
TEST(RenderFormatsRefusal, FfmpegWithoutTheEncoderIsRefusedNamingIt) {
  const fs::path dir = freshDir("encoder"), bin = dir / "bin";
  fs::create_directories(bin);
  {
    // An ffmpeg that lists libx264 only; any other use runs the real one.
    std::ofstream script(bin / "ffmpeg");
    script << "#!/bin/sh\nif [ \"$3\" = -encoders ]; then\n"
              "  printf ' V....D libx264   H.264\\n V..... png   PNG\\n'; exit 0\nfi\n"
              "exec /usr/bin/ffmpeg \"$@\"\n";
  }
  fs::permissions(bin / "ffmpeg", fs::perms::owner_all);
  const std::vector<std::string> env{"/usr/bin/env", "PATH=" + bin.string() + ":/usr/bin:/bin"};
  for (const auto& [name, encoder] :
       {std::pair{"m.webm", "libvpx-vp9"}, std::pair{"m.gif", "gif"}}) {
    const Ended e = render(dir / name, dir, env);
    EXPECT_TRUE(e.exited && e.status == 2) << e.output;
    EXPECT_NE(e.output.find(std::string("has no ") + encoder + " encoder"), std::string::npos)
        << e.output;
    EXPECT_EQ(filesIn(dir), (std::vector<std::string>{"bin", "log"}));
  }
  const Ended ok = render(dir / "m.mp4", dir, env);
  EXPECT_TRUE(ok.exited && ok.status == 0) << ok.output;
  EXPECT_TRUE(fs::is_regular_file(dir / "m.mp4"));
  fs::remove_all(dir);
}

namespace {

// Frame k of a render at fps and speed: the frames captured at t = k / (fps * speed).
void expectFramesAtTheirTimes(const std::string& integrator) {
  const efgsim::Scene scene =
      efgsim::loadScene(efgsim::test::scenepath("translational_joint.toml"),
                        {"solver.t_end=0.25", "solver.integrator=" + integrator});
  const efgsim::Model model = efgsim::buildModel(scene);
  const auto dyn = std::make_shared<const efgsim::Dynamics>(efgsim::Dynamics::build(model));
  efgsim::Simulator sim(dyn, model.solver);
  efgsim::State s = dyn->initialState();
  const double fps = 30.0, speed = 1.3;
  std::vector<double> times;
  for (int k = 0; k / (fps * speed) <= 0.25; ++k) times.push_back(k / (fps * speed));
  const efgsim::Captured c = efgsim::captureFrames(*dyn, sim, s, times);
  ASSERT_TRUE(c.ok) << sim.failure().message;
  ASSERT_EQ(c.frames.size(), times.size());
  for (std::size_t k = 0; k < times.size(); ++k) {
    EXPECT_DOUBLE_EQ(c.frames[k].data.t, times[k]) << "frame " << k;  // the overlay's time
    EXPECT_DOUBLE_EQ(c.frames[k].snap.t, times[k]) << "frame " << k;  // the drawing's
  }
}

}  // namespace

// The steps land on every frame time (dt = 1e-3 does not divide 1/39): frame k shows, and its
// overlay says, t = k / (fps * speed), with the constant step and with the adaptive pair.
TEST(RenderFormatsFrameTimes, FrameRequestedAtTShowsTimeT) {
  expectFramesAtTheirTimes("rk4");
  expectFramesAtTheirTimes("dopri5");
}

// An adaptive step cut at a landing time T ends on T exactly, also where t0 + (T - t0) rounds
// past T (T > 2 t0: the difference is not exact). Before, that landing was never visited and
// its frame was missing (taken at the step after it).
TEST(RenderFormatsFrameTimes, AdaptiveStepCutAtALandingTimeEndsOnIt) {
  const efgsim::Scene scene = efgsim::loadScene(efgsim::test::scenepath("translational_joint.toml"),
                                                {"solver.integrator=dopri5", "solver.dt=1e-6"});
  const efgsim::Model model = efgsim::buildModel(scene);
  const auto dyn = std::make_shared<const efgsim::Dynamics>(efgsim::Dynamics::build(model));
  efgsim::Simulator sim(dyn, model.solver);
  efgsim::State s = dyn->initialState();
  ASSERT_TRUE(sim.advance(s));  // h = 1e-6, far below the error allowed: the next is 5x
  const double t0 = s.t;
  double T = 0.0;
  for (double r = 2.1; r < 4.0 && T == 0.0; r += 1e-3)  // within the next step, 5 t0
    if (t0 + (r * t0 - t0) != r * t0) T = r * t0;
  ASSERT_GT(T, 0.0) << "no landing time whose difference rounds";
  std::vector<double> seen;
  sim.setLandingTimes({T}, [&](std::size_t, const efgsim::State& at) { seen.push_back(at.t); });
  ASSERT_TRUE(sim.advance(s));
  EXPECT_EQ(s.t, T);
  EXPECT_EQ(seen, std::vector<double>{T});
}

// Every dynamic scene in scenes/ (the new ones too, without listing them here) renders to an
// MP4 that ffprobe decodes with every frame: t = 0 .. 0.1 at 20 fps, 3 frames.
TEST(SceneMovies, EveryDynamicSceneRendersToAPlayableMp4) {
  const fs::path dir = freshDir("scenes");
  int rendered = 0;
  for (const auto& e : fs::directory_iterator(fs::path(EFGSIM_SOURCE_DIR) / "scenes")) {
    if (e.path().extension() != ".toml") continue;
    if (efgsim::loadScene(e.path().string()).spec.solver.kind != efgsim::SolverKind::Dynamic)
      continue;
    const fs::path movie = dir / (e.path().stem().string() + ".mp4");
    const Ended r = run({EFGSIM_BINARY, "render", e.path().string(), "--set", "solver.t_end=0.1",
                         "--fps", "20", "--size", "96x64", "-o", movie.string()},
                        dir);
    ASSERT_TRUE(r.exited && r.status == 0) << e.path() << ": " << r.output;
    const Ended p = run({"/usr/bin/ffprobe", "-v", "error", "-select_streams", "v:0",
                         "-count_frames", "-show_entries", "stream=codec_name,nb_read_frames",
                         "-of", "default=noprint_wrappers=1", movie.string()},
                        dir);
    ASSERT_TRUE(p.exited && p.status == 0) << p.output;
    EXPECT_NE(p.output.find("codec_name=h264\nnb_read_frames=3\n"), std::string::npos)
        << e.path() << ": " << p.output;
    ++rendered;
  }
  EXPECT_GE(rendered, 4);  // the paper's two, the four-bar and the slider-crank at least
}

namespace {

// A small XML reader for the ParaView files, independent of the writer: elements, their
// attributes (the five entities decoded) and text. Enough for VTK's ASCII XML; throws on
// anything malformed.
struct XmlNode {
  std::string name;
  std::map<std::string, std::string> attrs;
  std::string text;
  std::vector<XmlNode> children;
  std::vector<const XmlNode*> all(const std::string& tag) const {  // descendants named tag
    std::vector<const XmlNode*> out;
    for (const XmlNode& c : children) {
      if (c.name == tag) out.push_back(&c);
      for (const XmlNode* d : c.all(tag)) out.push_back(d);
    }
    return out;
  }
  const XmlNode& one(const std::string& tag) const {
    const auto found = all(tag);
    if (found.size() != 1) throw std::runtime_error("expected one <" + tag + ">");
    return *found[0];
  }
};

class XmlReader {
 public:
  explicit XmlReader(std::string text) : s_(std::move(text)) {}
  XmlNode document() {
    skipSpace();
    if (s_.compare(i_, 5, "<?xml") == 0) i_ = s_.find("?>", i_) + 2;
    skipSpace();
    XmlNode root = element();
    skipSpace();
    if (i_ != s_.size()) throw std::runtime_error("text after the root element");
    return root;
  }

 private:
  void skipSpace() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  void expect(char c) {
    if (i_ >= s_.size() || s_[i_] != c) throw std::runtime_error(std::string("expected ") + c);
    ++i_;
  }
  std::string nameToken() {
    const std::size_t b = i_;
    while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_'))
      ++i_;
    if (b == i_) throw std::runtime_error("expected a name at " + std::to_string(b));
    return s_.substr(b, i_ - b);
  }
  static std::string decoded(const std::string& v) {
    std::string out;
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (v[k] != '&') {
        out += v[k];
        continue;
      }
      const std::size_t end = v.find(';', k);
      const std::string e = v.substr(k + 1, end - k - 1);
      out += e == "amp" ? '&' : e == "lt" ? '<' : e == "gt" ? '>' : e == "quot" ? '"' : '\'';
      k = end;
    }
    return out;
  }
  XmlNode element() {
    XmlNode n;
    expect('<');
    n.name = nameToken();
    for (;;) {
      skipSpace();
      if (s_.compare(i_, 2, "/>") == 0) {
        i_ += 2;
        return n;
      }
      if (s_[i_] == '>') break;
      const std::string key = nameToken();
      expect('=');
      expect('"');
      const std::size_t end = s_.find('"', i_);
      n.attrs[key] = decoded(s_.substr(i_, end - i_));
      i_ = end + 1;
    }
    ++i_;
    for (;;) {
      const std::size_t lt = s_.find('<', i_);
      n.text += s_.substr(i_, lt - i_);
      i_ = lt;
      if (s_.compare(i_, 2, "</") == 0) {
        i_ += 2;
        if (nameToken() != n.name) throw std::runtime_error("unbalanced </" + n.name + ">");
        expect('>');
        return n;
      }
      n.children.push_back(element());
    }
  }
  std::string s_;
  std::size_t i_ = 0;
};

XmlNode readXml(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return XmlReader(std::string(std::istreambuf_iterator<char>(in), {})).document();
}

std::vector<double> numbers(const XmlNode& array) {
  std::istringstream in(array.text);
  std::vector<double> v;
  for (std::string w; in >> w;) v.push_back(std::stod(w));
  return v;
}

// The DataArray named `name` among the children of `parent` (PointData, FieldData, ...).
std::vector<double> arrayOf(const XmlNode& parent, const std::string& name) {
  for (const XmlNode& c : parent.children)
    if (c.name == "DataArray" && c.attrs.count("Name") && c.attrs.at("Name") == name)
      return numbers(c);
  throw std::runtime_error("no DataArray " + name + " in <" + parent.name + ">");
}

// history.csv as a header and rows.
std::vector<std::vector<double>> historyRows(const fs::path& file,
                                             std::vector<std::string>& header) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::stringstream h(line);
  for (std::string c; std::getline(h, c, ',');) header.push_back(c);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::stringstream r(line);
    rows.emplace_back();
    for (std::string c; std::getline(r, c, ',');) rows.back().push_back(std::stod(c));
  }
  return rows;
}

// -o joint.pvd: the translational joint over 0.2 s at 20 fps (frames at 0, 0.05, .., 0.2),
// with no EGL vendor (so no GL context could be made) and --gl egl.
Ended renderParaView(const fs::path& pvd, const fs::path& dir, const std::string& tEnd = "0.2") {
  return run({"/usr/bin/env", "__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent/egl_vendor.json",
              EFGSIM_BINARY, "render", efgsim::test::scenepath("translational_joint.toml"), "--set",
              "solver.t_end=" + tEnd, "--fps", "20", "--gl", "egl", "-o", pvd.string()},
             dir);
}

}  // namespace

// The .pvd lists one dataset per frame time, at the frame times exactly; each .vtp, read back
// by an XML reader of its own, holds both beams' centerlines whose ends are history.csv's
// (a run with the same settings: the same step grid, the frame times landed on) and whose
// points are the reference plus (u, v); the strains are zero at rest and finite. No GL context
// is needed (none could be made). Nothing else is left in the directory.
TEST(RenderFormatsParaView, SeriesReadBackMatchesTheHistoryAtTheFrameTimes) {
  const fs::path dir = freshDir("pvd"), pvd = dir / "joint.pvd";
  const Ended e = renderParaView(pvd, dir);
  ASSERT_TRUE(e.exited && e.status == 0) << e.output;
  EXPECT_EQ(e.output.find("efgsim: gl "), std::string::npos) << e.output;
  EXPECT_EQ(filesIn(dir), (std::vector<std::string>{"joint.pvd", "joint_vtp", "log"}));
  const Ended h = run({EFGSIM_BINARY, "run", efgsim::test::scenepath("translational_joint.toml"),
                       "--set", "solver.t_end=0.2", "--out", (dir / "run").string()},
                      dir);
  ASSERT_TRUE(h.exited && h.status == 0) << h.output;
  std::vector<std::string> header;
  const auto history = historyRows(dir / "run" / "history.csv", header);
  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<std::size_t>(it - header.begin());
  };

  const XmlNode collection = readXml(pvd);
  ASSERT_EQ(collection.name, "VTKFile");
  EXPECT_EQ(collection.attrs.at("type"), "Collection");
  const auto datasets = collection.all("DataSet");
  ASSERT_EQ(datasets.size(), 5u);
  double worst = 0.0;
  for (std::size_t k = 0; k < datasets.size(); ++k) {
    const double t = std::stod(datasets[k]->attrs.at("timestep"));
    EXPECT_EQ(t, static_cast<double>(k) * (1.0 / 20.0)) << "dataset " << k;
    const XmlNode vtp = readXml(dir / datasets[k]->attrs.at("file"));
    EXPECT_EQ(vtp.attrs.at("type"), "PolyData");
    const XmlNode& piece = vtp.one("Piece");
    const XmlNode& pointData = vtp.one("PointData");
    EXPECT_EQ(arrayOf(vtp.one("FieldData"), "TimeValue"), std::vector<double>{t});
    const std::vector<double> xyz = numbers(vtp.one("Points").one("DataArray"));
    const std::vector<double> u = arrayOf(pointData, "u"), v = arrayOf(pointData, "v"),
                              x = arrayOf(pointData, "x"), beam = arrayOf(pointData, "beam"),
                              node = arrayOf(pointData, "node");
    const std::size_t n = std::stoul(piece.attrs.at("NumberOfPoints"));
    ASSERT_EQ(xyz.size(), 3 * n);
    ASSERT_EQ(u.size(), n);
    EXPECT_EQ(piece.attrs.at("NumberOfLines"), "2");
    EXPECT_EQ(piece.attrs.at("NumberOfVerts"), "14");  // 5 + 9 nodes
    for (const char* strain : {"epsilon", "gamma", "kappa"})
      for (double s : arrayOf(pointData, strain)) {
        EXPECT_TRUE(std::isfinite(s)) << strain << " at t = " << t;
        if (k == 0) {
          EXPECT_EQ(s, 0.0) << strain << " at rest";
        }
      }
    // The row of the run at t (one per step: dt = 1e-3 over 0.2 s). The same step grid: a
    // frame time split off a step differs from the grid by round-off (measured 4.4e-16).
    const auto row = std::find_if(history.begin(), history.end(),
                                  [&](const auto& r) { return std::abs(r[0] - t) < 1e-9; });
    ASSERT_NE(row, history.end()) << "no history row at t = " << t;
    const double L[2] = {4.0, 20.0};
    for (std::size_t i = 0; i < n; ++i) {
      // Both beams lie along X from the origin: the reference point is (x, 0).
      EXPECT_NEAR(xyz[3 * i], x[i] + u[i], 1e-12) << i;
      EXPECT_NEAR(xyz[3 * i + 1], v[i], 1e-12) << i;
      EXPECT_EQ(xyz[3 * i + 2], 0.0);
      if (node[i] >= 0 || (x[i] != 0.0 && x[i] != L[static_cast<int>(beam[i])])) continue;
      const std::string b = beam[i] == 0 ? "M" : "N", end = x[i] == 0.0 ? "start" : "end";
      for (int c = 0; c < 2; ++c) {
        const double hist = (*row)[column(b + "." + end + "." + (c == 0 ? "x" : "y"))];
        worst = std::max(worst, std::abs(xyz[3 * i + c] - hist));
        EXPECT_NEAR(xyz[3 * i + c], hist, 1e-12) << b << "." << end << " at t = " << t;
      }
    }
    EXPECT_NEAR(arrayOf(vtp.one("FieldData"), "B.xi")[0], (*row)[column("B.xi")], 1e-9);
    EXPECT_NEAR(arrayOf(vtp.one("FieldData"), "A.reaction_x")[0], (*row)[column("A.reaction_x")],
                1e-6);
  }
  std::printf("largest |end position - history| over the frames: %.3g\n", worst);
  fs::remove_all(dir);
}

// --at with -o NAME.pvd: the series holds exactly the requested times, sorted, each dataset's
// TimeValue that time (the steps land on it: 0.0375 and 0.1234 are off the 1e-3 step grid),
// with no GL context; before, it was a directory of PNG frames named NAME.pvd. A movie name
// with --at is refused before simulating (exit 2, -o named), nothing written.
TEST(RenderFormatsParaView, AtTimesWriteTheSeriesAtExactlyThoseTimes) {
  const fs::path dir = freshDir("pvd-at"), pvd = dir / "joint.pvd";
  const Ended e =
      run({"/usr/bin/env", "__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent/egl_vendor.json",
           EFGSIM_BINARY, "render", efgsim::test::scenepath("translational_joint.toml"), "--set",
           "solver.t_end=0.2", "--at", "0.1234,0,0.0375", "-o", pvd.string()},
          dir);
  ASSERT_TRUE(e.exited && e.status == 0) << e.output;
  ASSERT_TRUE(fs::is_regular_file(pvd)) << e.output;
  EXPECT_EQ(filesIn(dir), (std::vector<std::string>{"joint.pvd", "joint_vtp", "log"}));
  const XmlNode collection = readXml(pvd);  // (all() points into it)
  const auto datasets = collection.all("DataSet");
  const std::vector<double> expected{0.0, 0.0375, 0.1234};
  ASSERT_EQ(datasets.size(), expected.size());
  for (std::size_t k = 0; k < datasets.size(); ++k) {
    EXPECT_EQ(std::stod(datasets[k]->attrs.at("timestep")), expected[k]) << k;
    const XmlNode vtp = readXml(dir / datasets[k]->attrs.at("file"));
    EXPECT_EQ(arrayOf(vtp.one("FieldData"), "TimeValue"), std::vector<double>{expected[k]});
  }
  EXPECT_EQ(filesIn(dir / "joint_vtp").size(), expected.size());
  fs::remove_all(dir);

  const fs::path refused = freshDir("at-movie");
  for (const std::string name : {"m.mp4", "m.webm", "m.GIF"}) {
    const Ended m =
        run({EFGSIM_BINARY, "render", efgsim::test::scenepath("translational_joint.toml"), "--set",
             "solver.t_end=20", "--at", "1,2", "-o", (refused / name).string()},
            refused);
    EXPECT_TRUE(m.exited && m.status == 2) << name << ": " << m.output;
    EXPECT_NE(m.output.find("-o " + (refused / name).string() +
                            ": --at draws one PNG per requested time, not a"),
              std::string::npos)
        << m.output;
    EXPECT_EQ(filesIn(refused), std::vector<std::string>{"log"}) << name;
  }
  fs::remove_all(refused);
}

// A .pvd that is a directory or a FIFO, or a frames' directory holding a file that is not a
// frame, is refused (exit 1, the path named) and nothing is written; a second, shorter series
// leaves only its own frames in the directory.
TEST(RenderFormatsParaView, RefusedPathsWriteNothingAndAShorterSeriesReplacesTheFrames) {
  const fs::path dir = freshDir("pvd-refused");
  fs::create_directory(dir / "dir.pvd");
  ASSERT_EQ(::mkfifo((dir / "fifo.pvd").c_str(), 0600), 0);
  fs::create_directory(dir / "taken_vtp");
  std::ofstream(dir / "taken_vtp" / "notes.txt") << "mine\n";
  for (const std::string name : {"dir.pvd", "fifo.pvd", "taken.pvd"}) {
    const Ended e = renderParaView(dir / name, dir);
    EXPECT_TRUE(e.exited && e.status == 1) << name << ": " << e.output;
    EXPECT_NE(e.output.find(name == "taken.pvd" ? "taken_vtp" : name), std::string::npos)
        << e.output;
    EXPECT_EQ(filesIn(dir), (std::vector<std::string>{"dir.pvd", "fifo.pvd", "log", "taken_vtp"}))
        << name;
  }
  EXPECT_EQ(filesIn(dir / "taken_vtp"), std::vector<std::string>{"notes.txt"});
  EXPECT_TRUE(fs::is_empty(dir / "dir.pvd"));
  ASSERT_EQ(renderParaView(dir / "s.pvd", dir, "0.2").status, 0);
  EXPECT_EQ(filesIn(dir / "s_vtp").size(), 5u);
  ASSERT_EQ(renderParaView(dir / "s.pvd", dir, "0.1").status, 0);
  EXPECT_EQ(filesIn(dir / "s_vtp"),
            (std::vector<std::string>{"s_000000.vtp", "s_000001.vtp", "s_000002.vtp"}));
  EXPECT_EQ(readXml(dir / "s.pvd").all("DataSet").size(), 3u);
  fs::remove_all(dir);
}

// A frame that cannot be written (a file-size limit of 8 KiB; a frame in motion is about 17 KB)
// fails the series: exit 1, the file named, and nothing left: no .pvd, no frames, no
// temporaries, and not the frames' directory that the run made.
TEST(RenderFormatsParaView, SeriesThatCannotBeWrittenLeavesNothing) {
  const fs::path dir = freshDir("pvd-fsize");
  const Ended e = efgsim::test::wait(efgsim::test::start(
      {EFGSIM_BINARY, "render", efgsim::test::scenepath("translational_joint.toml"), "--set",
       "solver.t_end=0.2", "--fps", "20", "-o", (dir / "joint.pvd").string()},
      dir / "log", 8));
  EXPECT_TRUE(e.exited && e.status == 1) << e.output;
  EXPECT_NE(e.output.find("joint_vtp/joint_00000"), std::string::npos) << e.output;
  EXPECT_EQ(filesIn(dir), std::vector<std::string>{"log"});
  fs::remove_all(dir);
}

namespace {

// The first contacts of `efgsim run` over the same window: summary.json's start times.
std::vector<double> contactStarts(const std::vector<std::string>& sets, const fs::path& dir) {
  std::vector<std::string> argv{EFGSIM_BINARY, "run",
                                efgsim::test::scenepath("translational_joint.toml")};
  for (const std::string& s : sets) argv.insert(argv.end(), {"--set", s});
  argv.insert(argv.end(), {"--out", (dir / "run").string()});
  const Ended e = run(argv, dir);
  EXPECT_TRUE(e.exited && e.status == 0) << e.output;
  std::ifstream in(dir / "run" / "summary.json");
  const auto j = nlohmann::json::parse(in);
  std::vector<double> starts;
  for (const auto& c : j["contacts"]) starts.push_back(c["start_time"].get<double>());
  fs::remove_all(dir / "run");
  return starts;
}

}  // namespace

// The frames of --events (captureFrames with events): one at each engagement, at its start
// exactly, among the frame times in time order.
TEST(RenderFormatsEvents, CapturedEngagementFramesAreAtTheContactStartsInTimeOrder) {
  const efgsim::Scene scene =
      efgsim::loadScene(efgsim::test::scenepath("translational_joint.toml"), {"solver.t_end=1.45"});
  const efgsim::Model model = efgsim::buildModel(scene);
  const auto dyn = std::make_shared<const efgsim::Dynamics>(efgsim::Dynamics::build(model));
  efgsim::Simulator sim(dyn, model.solver);
  efgsim::State s = dyn->initialState();
  std::vector<double> times;
  for (int k = 0; k <= 29; ++k) times.push_back(std::min(k * 0.05, 1.45));  // as render's
  const efgsim::Captured c = efgsim::captureFrames(*dyn, sim, s, times, {}, true);
  ASSERT_TRUE(c.ok) << sim.failure().message;
  const auto& contacts = sim.contacts();
  ASSERT_GE(contacts.size(), 2u) << "the first cluster of engagements starts at 1.3499";
  ASSERT_EQ(c.frames.size(), times.size() + contacts.size());
  std::size_t regular = 0, event = 0;
  for (std::size_t k = 0; k < c.frames.size(); ++k) {
    const efgsim::Frame& f = c.frames[k];
    if (k > 0) {
      EXPECT_LE(c.frames[k - 1].data.t, f.data.t) << "frame " << k;
    }
    if (f.contact < 0) {
      EXPECT_EQ(f.data.t, times[regular++]);
      continue;
    }
    EXPECT_EQ(f.contact, static_cast<int>(event)) << "the engagements in order";
    EXPECT_EQ(f.data.t, contacts[event].tStart) << "event " << event;
    EXPECT_EQ(f.snap.t, contacts[event].tStart) << "event " << event;
    // The stop's force is still zero there: the frame says the contact begins.
    EXPECT_EQ(f.data.joints.at(0).contact, "engaging") << "event " << event;
    ASSERT_EQ(f.snap.sleeves.size(), 1u);
    EXPECT_TRUE(f.snap.sleeves[0].engaged) << "event " << event;
    ++event;
  }
  EXPECT_EQ(event, contacts.size());
}

// render --events into a PNG directory: beside the frames, one event-t<T>.png per engagement, T
// the contact's start as summary.json gives it (to the 9 printed decimals); in an MP4 each is
// held for 0.5 s of video (5 frames at 10 fps).
TEST(RenderFormatsEvents, EachEngagementGetsAFrameNamedByItsStart) {
  const fs::path dir = freshDir("events");
  const std::vector<std::string> sets{"solver.t_end=1.4"};
  const std::vector<double> starts = contactStarts(sets, dir);
  ASSERT_GE(starts.size(), 1u);
  const fs::path pngs = dir / "frames";
  const Ended e =
      run({EFGSIM_BINARY, "render", efgsim::test::scenepath("translational_joint.toml"), "--set",
           "solver.t_end=1.4", "--fps", "10", "--size", "160x96", "--events", "-o", pngs.string()},
          dir);
  ASSERT_TRUE(e.exited && e.status == 0) << e.output;
  std::vector<std::string> expected;
  for (int k = 0; k <= 14; ++k) expected.push_back(fmt::format("frame_{:06d}.png", k));
  for (double t : starts) expected.push_back(fmt::format("event-t{:.9f}.png", t));
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(filesIn(pngs), expected);
  EXPECT_TRUE(fs::exists(pngs / fmt::format("event-t{:.9f}.png", starts[0])))
      << "the first contact, at " << fmt::format("{:.17g}", starts[0]);
  // The frames at the frame times are those of a render without --events, byte for byte.
  const fs::path plain = dir / "plain";
  const Ended q =
      run({EFGSIM_BINARY, "render", efgsim::test::scenepath("translational_joint.toml"), "--set",
           "solver.t_end=1.4", "--fps", "10", "--size", "160x96", "-o", plain.string()},
          dir);
  ASSERT_TRUE(q.exited && q.status == 0) << q.output;
  auto bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  for (int k = 0; k <= 14; ++k) {
    const std::string name = fmt::format("frame_{:06d}.png", k);
    EXPECT_TRUE(bytes(pngs / name) == bytes(plain / name)) << name;
  }

  const fs::path movie = dir / "m.mp4";
  const Ended m =
      run({EFGSIM_BINARY, "render", efgsim::test::scenepath("translational_joint.toml"), "--set",
           "solver.t_end=1.4", "--fps", "10", "--size", "160x96", "--events", "-o", movie.string()},
          dir);
  ASSERT_TRUE(m.exited && m.status == 0) << m.output;
  const Ended p = run({"/usr/bin/ffprobe", "-v", "error", "-select_streams", "v:0", "-count_frames",
                       "-show_entries", "stream=nb_read_frames", "-of",
                       "default=noprint_wrappers=1", movie.string()},
                      dir);
  ASSERT_TRUE(p.exited && p.status == 0) << p.output;
  EXPECT_NE(p.output.find(fmt::format("nb_read_frames={}\n", 15 + 5 * starts.size())),
            std::string::npos)
      << p.output;
  fs::remove_all(dir);
}

// --events where there can be none is refused before simulating, naming the option: a scene
// without end stops, and the adaptive pair and generalized-alpha, which locate no events.
TEST(RenderFormatsEvents, EventsWithoutEndStopsOrConstantStepsAreRefused) {
  const fs::path dir = freshDir("events-refused");
  const Ended none = run({EFGSIM_BINARY, "render", efgsim::test::scenepath("flying_spaghetti.toml"),
                          "--events", "-o", (dir / "out").string()},
                         dir);
  EXPECT_TRUE(none.exited && none.status == 2) << none.output;
  EXPECT_NE(none.output.find("--events: "), std::string::npos) << none.output;
  EXPECT_NE(none.output.find("has no joint with an end stop"), std::string::npos) << none.output;
  const Ended adaptive =
      run({EFGSIM_BINARY, "render", efgsim::test::scenepath("translational_joint.toml"), "--set",
           "solver.integrator=dopri5", "--events", "-o", (dir / "out").string()},
          dir);
  EXPECT_TRUE(adaptive.exited && adaptive.status == 2) << adaptive.output;
  EXPECT_NE(adaptive.output.find("--events: "), std::string::npos) << adaptive.output;
  EXPECT_NE(adaptive.output.find("the adaptive pair (solver.integrator = \"dopri5\") locates no"),
            std::string::npos)
      << adaptive.output;
  // Generalized-alpha records contacts from its steps' ends: it locates none either.
  const Ended alpha =
      run({EFGSIM_BINARY, "render", efgsim::test::scenepath("translational_joint.toml"), "--set",
           "solver.integrator=generalized_alpha", "--events", "-o", (dir / "out").string()},
          dir);
  EXPECT_TRUE(alpha.exited && alpha.status == 2) << alpha.output;
  EXPECT_NE(alpha.output.find("--events: "), std::string::npos) << alpha.output;
  EXPECT_NE(alpha.output.find("generalized-alpha (solver.integrator = \"generalized_alpha\") "
                              "locates no contact events"),
            std::string::npos)
      << alpha.output;
  EXPECT_EQ(filesIn(dir), std::vector<std::string>{"log"});
  fs::remove_all(dir);
}
