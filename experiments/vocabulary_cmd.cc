// sdslam vocabulary: trains the bag-of-words vocabulary of relocalisation on the ORB features
// of sequences' frames (docs/relocalisation.md).
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <opencv2/imgproc.hpp>

#include "experiments/command_line.h"
#include "experiments/commands.h"
#include "experiments/frame_source.h"
#include "experiments/option_fields.h"
#include "experiments/output_dir.h"
#include "experiments/progress.h"
#include "io/atomic_file.h"
#include "io/yaml_writer.h"
#include "slam/features/orb_matcher.h"
#include "slam/features/vocabulary.h"

namespace sdslam {

int VocabularyCommand(int argc, char** argv) {
  std::vector<std::string> sequences;
  std::string out;
  int every = 5;
  bool quiet = false;
  OrbOptions orb;
  VocabularyOptions vo;
  CommandLine cl(
      "vocabulary", "sdslam vocabulary --sequences SEQ [SEQ ...] --out DIR [options]",
      "Trains the bag-of-words vocabulary of relocalisation: ORB features (tool pixels masked "
      "where the\nsequence has masks) of every N-th frame of the sequences, clustered into a "
      "tree of branching^depth\nwords (k-majority, idf weights). Writes DIR/vocabulary.bin "
      "and DIR/vocabulary.yaml (how it was made);\n`sdslam run --vocabulary DIR` uses "
      "it.");
  cl.Plain("sequences", &sequences, "sequence folders to learn from");
  cl.Plain("out", &out, "vocabulary folder to write");
  cl.Int("every", "every", &every, "use every N-th frame");
  cl.Int("branching", "branching", &vo.branching, "children per node (k)");
  cl.Int("depth", "depth", &vo.depth, "levels (at most k^depth words)");
  cl.Int("iterations", "max_iterations", &vo.max_iterations, "k-majority iterations per node");
  cl.Uint64("seed", "seed", &vo.seed, "seed of the k-means++ seeding");
  AddFields(&cl.table(), "orb", &orb);
  cl.Flag("features", "orb.features");
  cl.PlainSwitch("quiet", &quiet, "no progress output");
  cl.Require("out");
  cl.Require("sequences");
  if (const int code = cl.Parse(argc, argv); code >= 0) return code;
  std::string why;
  if (every < 1) return ReportError("vocabulary", "every must be >= 1 (--every)", 2);
  if (!vo.Check(&why) || !orb.Check(&why)) return ReportError("vocabulary", cl.Explain(why), 2);
  const auto t0 = std::chrono::steady_clock::now();

  std::vector<cv::Mat> images;
  long descriptors = 0;
  YAML::Node used(YAML::NodeType::Sequence);
  for (size_t s = 0; s < sequences.size(); ++s) {
    std::unique_ptr<FrameSource> source;
    Status st = OpenSequenceSource(sequences[s], true, &source);
    if (!st.ok()) return ReportError("vocabulary", st.message(), 1);
    ProgressLine progress("vocabulary: " + sequences[s], quiet);
    int n = 0, taken = 0;
    for (;;) {
      SourceFrame f;
      bool got = false;
      st = source->Next(&f, &got);
      if (!st.ok()) return ReportError("vocabulary", st.message(), 1);
      if (!got) break;
      if (n++ % every != 0) continue;
      cv::Mat gray = f.image;
      if (gray.channels() == 3) cv::cvtColor(f.image, gray, cv::COLOR_BGR2GRAY);
      if (gray.channels() == 4) cv::cvtColor(f.image, gray, cv::COLOR_BGRA2GRAY);
      const OrbFeatures feats = OrbFeatures::Extract(gray, f.mask, orb);
      if (feats.size() == 0) continue;
      images.push_back(feats.descriptors().clone());
      descriptors += feats.size();
      ++taken;
      if (source->num_frames() > 0) progress.Update(n, source->num_frames());
    }
    progress.Finish();
    YAML::Node item;
    item["sequence"] = sequences[s];
    item["frames_used"] = taken;
    used.push_back(item);
  }
  if (descriptors == 0)
    return ReportError("vocabulary", "the sequences gave no ORB features to learn from", 1);
  if (!quiet)
    std::printf("vocabulary: clustering %ld descriptors of %zu frames into up to %d^%d words\n",
                descriptors, images.size(), vo.branching, vo.depth);
  const Vocabulary voc = Vocabulary::Train(images, vo);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  StagedOutputDir staged;
  Status st = staged.Begin(out, "vocabulary.yaml", "# sdslam vocabulary");
  if (st.ok()) st = voc.Save(staged.staging_dir() + "/vocabulary.bin");
  YamlWriter y;
  y.Comment("sdslam vocabulary");
  y.Value("command", JoinCommandLine(argc + 1, argv - 1));
  y.Node("sequences", used);
  y.Value("frames", static_cast<int>(images.size()));
  y.Value("descriptors", descriptors);
  y.Value("words", voc.num_words());
  y.Value("nodes", voc.num_nodes());
  y.Value("seconds", seconds);
  y.Node("config", cl.table().ToYaml());
  if (st.ok()) st = WriteFileAtomic(staged.staging_dir() + "/vocabulary.yaml", y.str());
  if (st.ok()) st = staged.Commit();
  if (!st.ok()) return ReportError("vocabulary", st.message(), 1);
  std::printf(
      "vocabulary: %d words (%d nodes) from %ld descriptors of %zu frames, %.1f s; wrote %s\n",
      voc.num_words(), voc.num_nodes(), descriptors, images.size(), seconds, out.c_str());
  return 0;
}

}  // namespace sdslam
