// The command line's masking (`--mask gt,cnn,border,bright | none`, docs/system.md): which
// mask providers (slam/masking) run on every frame, their options under `input.`, and the
// shipped tool segmenter.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/status.h"
#include "experiments/option_table.h"
#include "slam/masking/masks.h"

namespace sdslam {

inline constexpr const char* kDefaultToolSegmenter = "tool_segmenter";

struct MaskingInput {
  std::string mask;  // comma-separated providers; empty or "none": no mask
  BorderFilterOptions border;
  BrightFilterOptions bright;
  CnnMaskOptions cnn;
};

void AddMaskingFields(OptionTable* t, const std::string& prefix, MaskingInput* m);

struct MaskingSetup {
  bool gt = false;  // the sequence's ground-truth masks (the frame source reads them)
  std::vector<std::unique_ptr<MaskProvider>> providers;
  std::string cnn_model;  // model.onnx, when the CNN runs
  std::vector<std::string> names;
};
// Errors name the bad provider or the model file.
Status MakeMasking(const MaskingInput& in, MaskingSetup* out);

// The shipped segmenter's folder, or `dir` when given.
std::string ToolSegmenterDir(const std::string& dir);

}  // namespace sdslam
