#pragma once
// Checkpoints of an inspect session: the scene (its text and overrides, so that a checkpoint
// rebuilds its own model), the state t, step, q, qdot, W_ext, and the simulator's memo (contact
// records, step bookkeeping, generalized-alpha's algorithmic acceleration and Newton counts)
// with every double written as a C99 hex float, so that loading
// restores the run bit for bit. One JSON document per file, written atomically.
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/dynamics.hpp"
#include "engine/simulator.hpp"

namespace efgsim {

struct CheckpointError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Checkpoint {
  std::string sceneFile;  // as given to inspect (messages only)
  std::string sceneText;
  std::vector<std::string> sets;  // --set and `set` overrides, in order
  State state;
  SimulatorMemo memo;
  // The overlay's energy history, so that snapshots after a load look as before.
  long energyStride = 1;
  double energyScale = 0.0;
  std::vector<float> energy;
  std::vector<long> energySteps;
};

// Throws OutputError (tools/common/output_files.hpp) if the file cannot be written; never leaves a
// partial file under `path`.
void writeCheckpoint(const std::filesystem::path& path, const Checkpoint& c);
// Throws CheckpointError naming the file and what is wrong.
Checkpoint readCheckpoint(const std::filesystem::path& path);
// Checks a checkpoint against the model its own scene builds (dyn, and sim built on it, not yet
// restored): every number finite and in range, q and qdot of the model's size, 0 <= t <= t_end,
// step >= 0, constant steps (RK4, generalized-alpha) on their grid (or paused inside the next
// step at a contact's start, deepest point or end), generalized-alpha's acceleration empty or
// of the model's size and its time in [0, t], the contact records and open contacts consistent
// with the joints, sliders on their rails, the energy within the run's balance, the energy
// history finite and sized. Throws CheckpointError("FIELD: what is wrong"); the caller adds
// the file.
void checkCheckpoint(const Checkpoint& c, const Dynamics& dyn, const Simulator& sim);

}  // namespace efgsim
