// Every field of the libraries' options structs in an OptionTable, under a prefix: the one
// list of option names that the command lines, the config files and run.yaml share. The help
// lines are the fields' header comments, shortened.
#pragma once

#include <string>

#include "experiments/option_table.h"
#include "slam/system/options.h"

namespace sdslam {

void AddFields(OptionTable* t, const std::string& prefix, LkOptions* o);
void AddFields(OptionTable* t, const std::string& prefix, SsimOptions* o);
void AddFields(OptionTable* t, const std::string& prefix, TrackerOptions* o);
void AddFields(OptionTable* t, const std::string& prefix, SftOptions* o);
void AddFields(OptionTable* t, const std::string& prefix, KeypointOptions* o);
void AddFields(OptionTable* t, const std::string& prefix, WarpOptions* o);
void AddFields(OptionTable* t, const std::string& prefix, NrsfmOptions* o);
void AddFields(OptionTable* t, const std::string& prefix, ShapeFromNormalsOptions* o);
void AddFields(OptionTable* t, const std::string& prefix, IsometricRefineOptions* o);
void AddFields(OptionTable* t, const std::string& prefix, TemplateBuildOptions* o);
void AddFields(OptionTable* t, const std::string& prefix, AlignmentOptions* o);
void AddFields(OptionTable* t, const std::string& prefix, MappingOptions* o);
void AddFields(OptionTable* t, const std::string& prefix, KeyframeOptions* o);
void AddFields(OptionTable* t, const std::string& prefix, OrbOptions* o);
void AddFields(OptionTable* t, const std::string& prefix, OrbMatchOptions* o);
void AddFields(OptionTable* t, const std::string& prefix, DefslamOptions* o);
void AddFields(OptionTable* t, const std::string& prefix, SystemOptions* o);

}  // namespace sdslam
