#include "experiments/assets.h"

#include <filesystem>

namespace sdslam {

std::string AssetPath(const std::string& relative) {
  std::string path = SDSLAM_SOURCE_DIR;  // appended: GCC 12's -Wrestrict false positive
  path.append("/assets/");
  path.append(relative);
  return path;
}

std::string VocabularyFile(const std::string& dir_or_file) {
  std::error_code ec;
  return std::filesystem::is_directory(dir_or_file, ec) ? dir_or_file + "/vocabulary.bin"
                                                        : dir_or_file;
}

Status LoadRelocalisationVocabulary(const RelocalisationOptions& o,
                                    std::shared_ptr<const Vocabulary>* out, std::string* path) {
  *path = VocabularyFile(o.vocabulary.empty()
                             ? AssetPath(std::string("vocabulary/") + kDefaultVocabulary)
                             : o.vocabulary);
  auto v = std::make_shared<Vocabulary>();
  Status st = Vocabulary::Load(*path, v.get());
  if (!st.ok())
    return Status::Error(st.message() +
                         " (relocalisation.vocabulary; relocalisation.enabled false runs without)");
  *out = std::move(v);
  return Status::Ok();
}

}  // namespace sdslam
