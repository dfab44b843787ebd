// The data files the project ships in assets/ (docs/formats.md), found in the source tree.
#pragma once

#include <memory>
#include <string>

#include "core/status.h"
#include "slam/features/vocabulary.h"
#include "slam/relocalization/relocaliser.h"

namespace sdslam {

// The bag-of-words vocabulary relocalisation loads unless told otherwise.
inline constexpr const char* kDefaultVocabulary = "sdslam_orb";

// SDSLAM_SOURCE_DIR/assets/`relative`.
std::string AssetPath(const std::string& relative);
// A vocabulary folder's file (DIR/vocabulary.bin), or the file itself when given one.
std::string VocabularyFile(const std::string& dir_or_file);
// The vocabulary `o.vocabulary` names (the shipped one when empty); `path` gets the file read.
Status LoadRelocalisationVocabulary(const RelocalisationOptions& o,
                                    std::shared_ptr<const Vocabulary>* out, std::string* path);

}  // namespace sdslam
