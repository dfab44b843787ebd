// The fuzz suite's targets: every reader of a file a user hands sdslam, driven by bytes. A
// target writes the bytes where the reader expects its file (inside a small generated sequence
// or run folder), calls the reader and, when the reader accepts the input, checks that what it
// returns is well formed: finite numbers, unit quaternions, increasing timestamps and frames,
// indices in range, images of the calibrated size. The suite's claim: never a crash, never a
// hang, and either a clean error or well-formed output (issue 18; docs/testing.md).
#pragma once

#include <string>
#include <vector>

namespace sdslam::fuzz {

struct Target {
  std::string name;
  std::vector<std::string> seeds;  // valid inputs the mutator starts from
  int index = 0;
};

// The fixture: a 3-frame 48x36 sequence, a run folder and a small vocabulary in a temporary
// folder (created on first use, removed at exit).
const std::vector<Target>& Targets();
const Target* FindTarget(const std::string& name);

struct Outcome {
  bool accepted = false;  // the reader returned Ok
  std::string error;      // its message when it did not (must be non-empty)
  std::string garbage;    // non-empty: accepted, but the output is not well formed
};
Outcome RunTarget(const Target& target, const std::string& data);

}  // namespace sdslam::fuzz
