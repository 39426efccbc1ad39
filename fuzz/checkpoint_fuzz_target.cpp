// The fuzz target of checkpoint loading (tools/inspect/checkpoint.hpp, `inspect load`): the
// bytes as a checkpoint file loaded into a session of the joint scene (t_end = 0.05). Loading
// may only end in a CheckpointError or a SceneError (the checkpoint's own scene); a checkpoint
// that loads must run on (a few steps; a solver failure is a result). A checkpoint whose scene
// is large (fuzz_util.hpp) is not loaded: building it is cost, not a bug.
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "fuzz/fuzz_util.hpp"
#include "tools/inspect/checkpoint.hpp"
#include "tools/inspect/session.hpp"

namespace {

const std::vector<std::string> kSets = {"solver.t_end=0.05"};
volatile std::sig_atomic_t gStop = 0;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string sceneFile = EFGSIM_SOURCE_DIR "/scenes/translational_joint.toml";
  static std::unique_ptr<efgsim::InspectSession> session;
  static const std::string file = (efgsim::fuzz::privateDir() / "checkpoint.json").string();
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  // The scene a checkpoint carries is built only if small.
  try {
    const efgsim::Checkpoint c = efgsim::readCheckpoint(file);
    if (!efgsim::fuzz::small(efgsim::parseScene(c.sceneText, c.sceneFile, c.sets))) return 0;
  } catch (const std::exception&) {
    // load gives the error below
  }
  if (!session || session->sets() != kSets || session->scene().file != sceneFile)
    session = std::make_unique<efgsim::InspectSession>(sceneFile, kSets, &gStop);
  else
    session->reset();
  bool loaded = false;
  try {
    session->load(file);
    loaded = true;
  } catch (const efgsim::CheckpointError& e) {
    efgsim::fuzz::check(*e.what() != '\0');
  } catch (const efgsim::SceneError& e) {
    efgsim::fuzz::check(!e.message.empty());
  }
  if (loaded) session->step(5);
  return 0;
}
