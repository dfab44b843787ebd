// The commands against hostile input and faults, run as a user would (issue 18): each case here
// crashed, lost data, wrote garbage or ended silently before the fix.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "io/run_io.h"
#include "io/sequence.h"
#include "tests/experiments/run_sdslam.h"
#include "tests/test_util.h"

namespace sdslam {
namespace {

namespace fs = std::filesystem;
using testing::ReadAll;
using testing::Result;
using testing::RunSdslam;
using testing::TempDir;
using testing::WriteAll;

const char* kSmall = " --width 96 --height 72 --grid 21 --quiet";

bool Has(const Result& r, const std::string& text) {
  return r.output.find(text) != std::string::npos;
}

// Defects 4 and 3: track and nrsfm wrote into folders of the user's; nothing is removed that
// sdslam did not create.
TEST(HostileCommands, TrackAndNrsfmRefuseFoldersTheyDidNotWrite) {
  TempDir dir;
  const std::string seq = dir / "seq";
  ASSERT_EQ(RunSdslam("simulate --scene mandala --level 1 --frames 21 --out " + seq + kSmall).code,
            0);
  const std::string mine = dir / "mine";
  fs::create_directory(mine);
  WriteAll(mine + "/metrics.json", "{\"my\": \"results\"}");
  WriteAll(mine + "/tracks.csv", "precious");
  Result r = RunSdslam("track --sequence " + seq + " --out " + mine + " --quiet");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(Has(r, "was not written by sdslam")) << r.output;
  r = RunSdslam("nrsfm --sequence " + seq + " --keyframes 0,5,10,15,20 --out " + mine);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_EQ(ReadAll(mine + "/metrics.json"), "{\"my\": \"results\"}");
  EXPECT_EQ(ReadAll(mine + "/tracks.csv"), "precious");
  // Their own outputs are replaced as before.
  const std::string t = dir / "t";
  ASSERT_EQ(RunSdslam("track --sequence " + seq + " --out " + t + " --quiet --frames 5").code, 0);
  r = RunSdslam("track --sequence " + seq + " --out " + t + " --quiet --frames 4");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(ReadAll(t + "/metrics.json").find("\"frames\": 4"), std::string::npos);
  r = RunSdslam("track --sequence " + seq + " --out " + t + " --quiet --frames -5");
  EXPECT_EQ(r.code, 2) << r.output;
  // A user folder called like the old fixed staging name survives a simulate.
  fs::create_directory(dir / "seq2.partial");
  WriteAll(dir / "seq2.partial/data", "keep");
  ASSERT_EQ(RunSdslam("simulate --scene mandala --frames 2 --out " + (dir / "seq2") + kSmall).code,
            0);
  EXPECT_EQ(ReadAll(dir / "seq2.partial/data"), "keep");
  // Re-simulating over a sequence that now holds a run folder refuses and keeps the run.
  ASSERT_EQ(
      RunSdslam("sft --sequence " + (dir / "seq2") + " --out " + (dir / "seq2/run") + " --quiet")
          .code,
      0);
  r = RunSdslam("simulate --scene mandala --frames 2 --out " + (dir / "seq2") + kSmall);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(Has(r, "sdslam did not write there (run/)")) << r.output;
  EXPECT_TRUE(fs::exists(dir / "seq2/run/run.yaml"));
}

// Defect 5: --fps 1e-60 made timestamps of 1e57 and the formatter wrote its raw buffer.
TEST(HostileCommands, AbsurdRatesAndOptionValuesAreRefused) {
  TempDir dir;
  Result r =
      RunSdslam("simulate --scene mandala --frames 2 --fps 1e-60 --out " + (dir / "s") + kSmall);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(Has(r, "fps 1e-60 out of range")) << r.output;
  EXPECT_FALSE(fs::exists(dir / "s"));
  ASSERT_EQ(RunSdslam("simulate --scene mandala --frames 2 --out " + (dir / "s") + kSmall).code, 0);
  r = RunSdslam("run --sequence " + (dir / "s") + " --out " + (dir / "r") +
                " --quiet --ssim-local-map -0.5");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(Has(r, "ssim.threshold must be in [0")) << r.output;
  // A times.txt that goes back in time is named, not passed on to the outputs.
  WriteAll(dir / "s/times.txt", "0.0\n-1.0\n");
  r = RunSdslam("run --sequence " + (dir / "s") + " --out " + (dir / "r") + " --quiet");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(Has(r, "times.txt:2: timestamp -1.0 does not increase")) << r.output;
}

// Defect 7: an absurd calibration ran to the end with every frame NOT_INITIALIZED and no word.
TEST(HostileCommands, ACalibrationWithAbsurdValuesIsNamed) {
  TempDir dir;
  fs::create_directory(dir / "images");
  cv::Mat img = testing::BlurredNoise(96, 72, 1, 2.0);
  for (int i = 0; i < 3; ++i)
    ASSERT_TRUE(cv::imwrite(dir / ("images/" + std::to_string(i) + ".png"), img));
  WriteAll(dir / "calib.yaml",
           "%YAML:1.0\n---\nCamera.fx: 80\nCamera.fy: 80\nCamera.cx: 1e20\nCamera.cy: 36\n"
           "Camera.width: 96\nCamera.height: 72\n");
  Result r = RunSdslam("run --images " + (dir / "images") + " --calib " + (dir / "calib.yaml") +
                       " --out " + (dir / "r") + " --quiet");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(Has(r, "calib.yaml: principal point must be finite")) << r.output;
  // A run that cannot initialise (a flat grey image has no keypoints) says why at its end.
  img.setTo(128);
  for (int i = 0; i < 3; ++i)
    ASSERT_TRUE(cv::imwrite(dir / ("images/" + std::to_string(i) + ".png"), img));
  WriteAll(dir / "calib.yaml",
           "%YAML:1.0\n---\nCamera.fx: 80\nCamera.fy: 80\nCamera.cx: 48\nCamera.cy: 36\n"
           "Camera.width: 96\nCamera.height: 72\n");
  r = RunSdslam("run --images " + (dir / "images") + " --calib " + (dir / "calib.yaml") +
                " --out " + (dir / "r") + " --quiet");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(Has(r, "warning: the system never initialised (last frame: ")) << r.output;
  EXPECT_NE(ReadAll(dir / "r/run.yaml").find("not_initialised_because"), std::string::npos);
}

// Defect 8: a video decoded only in part ended with rc 0 and no warning.
TEST(HostileCommands, AVideoThatEndsEarlyIsReported) {
  TempDir dir;
  const std::string video = dir / "v.avi";
  {
    cv::VideoWriter w(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, cv::Size(96, 72));
    if (!w.isOpened()) GTEST_SKIP() << "OpenCV here cannot write an MJPG AVI";
    cv::Mat img;
    for (int i = 0; i < 30; ++i) {
      cv::cvtColor(testing::BlurredNoise(96, 72, i, 2.0), img, cv::COLOR_GRAY2BGR);
      w.write(img);
    }
  }
  cv::VideoCapture probe(video);
  const int announced = static_cast<int>(probe.get(cv::CAP_PROP_FRAME_COUNT));
  if (announced != 30) GTEST_SKIP() << "the video backend reports " << announced << " frames";
  probe.release();
  // Cut the file in half: the header still announces 30 frames.
  std::string data = ReadAll(video);
  WriteAll(video, data.substr(0, data.size() / 2));
  cv::VideoCapture cut(video);
  if (!cut.isOpened()) GTEST_SKIP() << "the video backend does not open a truncated AVI";
  WriteAll(dir / "calib.yaml",
           "%YAML:1.0\n---\nCamera.fx: 80\nCamera.fy: 80\nCamera.cx: 48\nCamera.cy: 36\n"
           "Camera.width: 96\nCamera.height: 72\n");
  const Result r = RunSdslam("run --video " + video + " --calib " + (dir / "calib.yaml") +
                             " --out " + (dir / "r") + " --quiet");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(Has(r, "announced 30 frames, only ")) << r.output;
  EXPECT_NE(ReadAll(dir / "r/run.yaml").find("input_warning"), std::string::npos);
}

// The fault test: killed at random moments, an output folder is absent, the old complete one or
// the new complete one, never partial; two writers at once: one fails cleanly.
bool CompleteSequence(const std::string& dir, int* frames) {
  SequenceReader seq;
  if (!seq.Open(dir).ok()) return false;
  std::vector<StampedPose> poses;
  std::vector<TrackRow> tracks;
  if (!seq.LoadPoses(&poses).ok() || !seq.LoadTracks(&tracks).ok()) return false;
  for (int f = 0; f < seq.num_frames(); ++f) {
    cv::Mat img, depth;
    if (!seq.LoadImage(f, &img).ok() || !seq.LoadDepth(f, &depth).ok()) return false;
  }
  *frames = seq.num_frames();
  return true;
}

bool CompleteRun(const std::string& dir, int* frames) {
  RunData run;
  if (!ReadRun(dir, &run).ok() || !fs::is_regular_file(dir + "/run.yaml")) return false;
  *frames = static_cast<int>(run.frames.size());
  return true;
}

pid_t Spawn(const std::string& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string cmd = std::string("exec ") + SDSLAM_BIN + " " + args + " >/dev/null 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

TEST(FaultTest, KilledWritersLeaveTheOldOrTheNewOutputNeverAPartialOne) {
  TempDir dir;
  const std::string seq = dir / "seq", run = dir / "run";
  const std::string old_seq = "simulate --scene mandala --frames 3 --out " + seq + kSmall;
  const std::string new_seq = "simulate --scene mandala --frames 12 --out " + seq + kSmall;
  const std::string old_run = "run --sequence " + seq + " --frames 4 --out " + run + " --quiet";
  const std::string new_run = "run --sequence " + seq + " --frames 9 --out " + run + " --quiet";
  std::mt19937 rng(18);
  int outcomes[3] = {0, 0, 0};  // absent, old, new
  for (int trial = 0; trial < 6; ++trial) {
    const bool is_run = trial % 2 == 1;
    fs::remove_all(seq);
    fs::remove_all(run);
    const bool existing = trial % 4 < 2;  // half the trials replace an earlier output
    if (is_run) {
      ASSERT_EQ(RunSdslam(new_seq).code, 0);
      if (existing) {
        ASSERT_EQ(RunSdslam(old_run).code, 0);
      }
    } else if (existing) {
      ASSERT_EQ(RunSdslam(old_seq).code, 0);
    }
    const pid_t pid = Spawn(is_run ? new_run : new_seq);
    std::this_thread::sleep_for(
        std::chrono::milliseconds(std::uniform_int_distribution<int>(0, is_run ? 1500 : 400)(rng)));
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    const std::string out = is_run ? run : seq;
    int frames = -1;
    if (!fs::exists(out)) {
      ++outcomes[0];
    } else {
      const bool complete = is_run ? CompleteRun(out, &frames) : CompleteSequence(out, &frames);
      ASSERT_TRUE(complete) << "trial " << trial << ": " << out << " is partial";
      const int old_frames = is_run ? 4 : 3, new_frames = is_run ? 9 : 12;
      ASSERT_TRUE(frames == old_frames || frames == new_frames) << frames;
      ++outcomes[frames == new_frames ? 2 : 1];
    }
    // The next writer is not blocked by what the killed one left (its lock died with it).
    ASSERT_EQ(RunSdslam(is_run ? new_run : new_seq).code, 0) << "trial " << trial;
  }
  std::printf("after kill -9: %d absent, %d old, %d new\n", outcomes[0], outcomes[1], outcomes[2]);
}

TEST(FaultTest, TwoWritersToOneFolderOneFailsCleanlyAndTheResultIsWhole) {
  TempDir dir;
  const std::string seq = dir / "seq";
  const std::string cmd = "simulate --scene mandala --frames 30 --out " + seq + kSmall;
  const pid_t a = Spawn(cmd), b = Spawn(cmd);
  int sa = 0, sb = 0;
  waitpid(a, &sa, 0);
  waitpid(b, &sb, 0);
  const int ca = WEXITSTATUS(sa), cb = WEXITSTATUS(sb);
  // Either one lost the race for the lock (exit 1, at once), or they ran one after the other.
  EXPECT_TRUE((ca == 0 && cb == 1) || (ca == 1 && cb == 0) || (ca == 0 && cb == 0))
      << ca << " " << cb;
  int frames = 0;
  ASSERT_TRUE(CompleteSequence(seq, &frames));
  EXPECT_EQ(frames, 30);
  const Result again = RunSdslam(cmd);
  EXPECT_EQ(again.code, 0) << again.output;
}

}  // namespace
}  // namespace sdslam
