#include "shoal/common/run_recorder.hpp"

#include <spdlog/spdlog.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace shoal {

CsvTable::CsvTable(const std::filesystem::path& path, std::vector<std::string> columns)
    : path_(path), columns_(std::move(columns)), out_(path, std::ios::out | std::ios::trunc | std::ios::binary) {
  if (!out_) throw std::runtime_error("cannot write " + path.string() + ": " + std::strerror(errno));
  if (columns_.empty()) throw std::invalid_argument(path.string() + ": a table needs at least one column");
  std::vector<std::string> header = columns_;
  row_cells(header);
  out_.flush();
}

void CsvTable::row_cells(const std::vector<std::string>& cells) {
  if (cells.size() != columns_.size()) throw_width(cells.size());
  line_.clear();
  for (const auto& cell : cells) append(cell);
  line_.back() = '\n';
  out_ << line_;
}

void CsvTable::flush() {
  out_.flush();
  if (!out_) throw std::runtime_error("cannot write " + path_.string() + ": " + std::strerror(errno));
}

void CsvTable::throw_width(size_t got) const {
  throw std::invalid_argument(path_.string() + ": a row of " + std::to_string(got) + " cells for " +
                              std::to_string(columns_.size()) + " columns");
}

RunRecorder::RunRecorder(std::filesystem::path run_dir) : run_dir_(std::move(run_dir)) {
  std::filesystem::create_directories(run_dir_);
}

RunRecorder::~RunRecorder() {
  try {
    flush();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());  // never from a destructor
  }
}

CsvTable& RunRecorder::table(const std::string& name, std::vector<std::string> columns) {
  if (tables_.contains(name)) throw std::invalid_argument("run table " + name + " opened twice");
  auto table = std::make_unique<CsvTable>(run_dir_ / (name + ".csv"), std::move(columns));
  return *tables_.emplace(name, std::move(table)).first->second;
}

void RunRecorder::on_time(double t_s) {
  const auto second = static_cast<int64_t>(std::floor(t_s));
  if (second != flushed_second_) {
    flushed_second_ = second;
    flush();
  }
}

void RunRecorder::flush() {
  for (auto& [name, table] : tables_) table->flush();
}

}  // namespace shoal
