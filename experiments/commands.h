// The subcommands of the `sdslam` tool. Each takes argv from the subcommand's name on and
// returns the process exit code (0 ok, 1 failure, 2 bad usage).
#pragma once

namespace sdslam {

int SimulateCommand(int argc, char** argv);
int EvaluateCommand(int argc, char** argv);
int TrackCommand(int argc, char** argv);
int SftCommand(int argc, char** argv);
int NrsfmCommand(int argc, char** argv);
int RunCommand(int argc, char** argv);
int SweepCommand(int argc, char** argv);
int VocabularyCommand(int argc, char** argv);
int SegmentCommand(int argc, char** argv);
int ReportCommand(int argc, char** argv);

}  // namespace sdslam
