// The vocabulary the project ships (assets/vocabulary/sdslam_orb), for tests and benches that
// run the system with relocalisation.
#pragma once

#include <memory>
#include <string>

#include "core/check.h"
#include "slam/features/vocabulary.h"

namespace sdslam::testing {

inline std::shared_ptr<const Vocabulary> ShippedVocabulary() {
  static std::shared_ptr<const Vocabulary> v = [] {
    auto voc = std::make_shared<Vocabulary>();
    // Appended: `std::string(dir) + "..."` trips GCC 12's -Warray-bounds (a false positive).
    std::string path = SDSLAM_SOURCE_DIR;
    path.append("/assets/vocabulary/sdslam_orb/vocabulary.bin");
    const Status st = Vocabulary::Load(path, voc.get());
    SDSLAM_CHECK_MSG(st.ok(), st.message());
    return voc;
  }();
  return v;
}

}  // namespace sdslam::testing
