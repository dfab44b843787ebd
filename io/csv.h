// CsvTable: a CSV file with a header line, read whole; columns are found by name so that
// files may carry more columns than a reader needs. Errors name the file, line and column.
#pragma once

#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "core/status.h"

namespace sdslam {

class CsvTable {
 public:
  Status Read(const std::string& path);
  // Index of a required column; fails naming the file and the missing column.
  Status Column(const std::string& name, int* index) const;
  bool HasColumn(const std::string& name) const;
  size_t num_rows() const { return rows_.size(); }
  std::string_view Field(size_t row, int column) const { return rows_[row][column]; }
  // Parses a field; fails naming file:line, column and value.
  Status GetDouble(size_t row, int column, double* v) const;
  // Integers are counts and indices: within lo..hi (by default 0..INT_MAX, what an int holds).
  Status GetInt(size_t row, int column, long* v, long lo = 0,
                long hi = std::numeric_limits<int>::max()) const;
  const std::string& path() const { return path_; }

 private:
  std::string path_, text_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string_view>> rows_;
  std::vector<int> line_of_row_;
};

}  // namespace sdslam
