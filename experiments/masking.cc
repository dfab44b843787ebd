#include "experiments/masking.h"

#include <sstream>

#include "experiments/assets.h"

namespace sdslam {

void AddMaskingFields(OptionTable* t, const std::string& p, MaskingInput* m) {
  auto P = [&](const char* name) {
    std::string s = p;
    s.append(".");
    s.append(name);
    return s;
  };
  t->String(P("mask"), &m->mask,
            "pixels to avoid: gt (the sequence's tool masks), cnn (the tool segmenter), border, "
            "bright, comma-separated; none");
  t->Int(P("border.top"), &m->border.top, "border filter: rows masked at the top");
  t->Int(P("border.bottom"), &m->border.bottom, "border filter: rows masked at the bottom");
  t->Int(P("border.left"), &m->border.left, "border filter: columns masked at the left");
  t->Int(P("border.right"), &m->border.right, "border filter: columns masked at the right");
  t->Int(P("border.dark_threshold"), &m->border.dark_threshold,
         "border filter: also pixels darker than this grey level; 0: off");
  t->Int(P("bright.threshold"), &m->bright.threshold,
         "bright filter: pixels at least this grey level (specular highlights)");
  t->String(P("cnn.model"), &m->cnn.model,
            std::string("tool segmenter folder (model.onnx, model.yaml); empty: assets/models/") +
                kDefaultToolSegmenter);
  t->Double(P("cnn.threshold"), &m->cnn.threshold,
            "tool probability above which a pixel is masked; 0: the model's own (model.yaml "
            "threshold, 0.5 if none)");
  t->Int(P("cnn.refine_radius"), &m->cnn.refine_radius,
         "guided-filter radius (pixels of a 640-wide frame) on the tool probability; -1: the "
         "model's own (model.yaml refine_radius), 0: off");
  t->Int(P("cnn.edge_margin"), &m->cnn.edge_margin,
         "only the mask's components that come within this many pixels of the frame's edge are "
         "kept (tools enter the view from its edge); -1: every component");
}

std::string ToolSegmenterDir(const std::string& dir) {
  return dir.empty() ? AssetPath(std::string("models/") + kDefaultToolSegmenter) : dir;
}

Status MakeMasking(const MaskingInput& in, MaskingSetup* out) {
  *out = MaskingSetup();
  std::string why;
  if (!in.border.Check(&why)) return Status::Error("border." + why);
  if (!in.bright.Check(&why)) return Status::Error("bright." + why);
  if (!in.cnn.Check(&why)) return Status::Error("cnn." + why);
  std::stringstream ss(in.mask);
  std::string name;
  std::vector<std::string> names;
  while (std::getline(ss, name, ','))
    if (!name.empty()) names.push_back(name);
  for (const std::string& n : names) {
    if (n == "none") {
      if (names.size() > 1) return Status::Error("mask: none cannot be combined with others");
      continue;
    }
    for (const std::string& seen : out->names)
      if (seen == n) return Status::Error("mask: " + n + " given twice");
    if (n == "gt") {
      out->gt = true;
    } else if (n == "border") {
      out->providers.push_back(MakeBorderFilter(in.border));
    } else if (n == "bright") {
      out->providers.push_back(MakeBrightFilter(in.bright));
    } else if (n == "cnn") {
      ToolSegmenter s;
      SDSLAM_RETURN_IF_ERROR(LoadToolSegmenter(ToolSegmenterDir(in.cnn.model), &s));
      out->cnn_model = s.path;
      out->providers.push_back(MakeCnnMask(std::move(s), in.cnn));
    } else {
      return Status::Error("mask: unknown provider '" + n + "' (gt, cnn, border, bright, none)");
    }
    out->names.push_back(n);
  }
  return Status::Ok();
}

}  // namespace sdslam
