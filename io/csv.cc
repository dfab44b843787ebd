#include "io/csv.h"

#include "io/atomic_file.h"
#include "io/text_io.h"

namespace sdslam {

Status CsvTable::Read(const std::string& path) {
  path_ = path;
  SDSLAM_RETURN_IF_ERROR(ReadFileToString(path, &text_));
  const auto lines = SplitLines(text_);
  size_t first = 0;
  while (first < lines.size() && (Trim(lines[first]).empty() || Trim(lines[first]).front() == '#'))
    ++first;
  if (first == lines.size()) return Status::Error(path + ": empty file (no header line)");
  header_.clear();
  for (auto f : SplitFields(lines[first], ',')) header_.emplace_back(f);
  rows_.clear();
  line_of_row_.clear();
  for (size_t i = first + 1; i < lines.size(); ++i) {
    if (Trim(lines[i]).empty() || Trim(lines[i]).front() == '#') continue;
    auto fields = SplitFields(lines[i], ',');
    if (fields.size() < header_.size())
      return Status::Error(path + ":" + std::to_string(i + 1) + ": " +
                           std::to_string(fields.size()) + " fields, the header has " +
                           std::to_string(header_.size()));
    rows_.push_back(std::move(fields));
    line_of_row_.push_back(static_cast<int>(i + 1));
  }
  return Status::Ok();
}

bool CsvTable::HasColumn(const std::string& name) const {
  for (const auto& h : header_)
    if (h == name) return true;
  return false;
}

Status CsvTable::Column(const std::string& name, int* index) const {
  for (size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == name) {
      *index = static_cast<int>(i);
      return Status::Ok();
    }
  std::string have;
  for (const auto& h : header_) have += (have.empty() ? "" : ",") + h;
  return Status::Error(path_ + ": missing column '" + name + "' (header: " + have + ")");
}

Status CsvTable::GetDouble(size_t row, int column, double* v) const {
  if (ParseDouble(rows_[row][column], v)) return Status::Ok();
  return Status::Error(path_ + ":" + std::to_string(line_of_row_[row]) + ": column '" +
                       header_[column] + "' is not a number: '" + std::string(rows_[row][column]) +
                       "'");
}

Status CsvTable::GetInt(size_t row, int column, long* v, long lo, long hi) const {
  if (ParseInt(rows_[row][column], v)) {
    if (*v >= lo && *v <= hi) return Status::Ok();
    return Status::Error(path_ + ":" + std::to_string(line_of_row_[row]) + ": column '" +
                         header_[column] + "' value " + std::to_string(*v) + " out of range " +
                         std::to_string(lo) + ".." + std::to_string(hi));
  }
  return Status::Error(path_ + ":" + std::to_string(line_of_row_[row]) + ": column '" +
                       header_[column] + "' is not an integer: '" +
                       std::string(rows_[row][column]) + "'");
}

}  // namespace sdslam
