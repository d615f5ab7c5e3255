#pragma once
// Run records (DESIGN.md, "Run records"): CSV time series with documented columns, flushed
// every simulated second and on every fault, so a run that crashes leaves readable files.
// Numbers are written in their shortest round-trip form (std::to_chars), so the same run
// gives the same bytes.
#include <charconv>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace shoal {

// Appends one CSV cell to line: a cell with a comma, quote or line break is quoted (RFC 4180),
// so free text such as a fault's description keeps the row's width.
inline void append_csv_cell(std::string& line, std::string_view text) {
  if (text.find_first_of(",\"\n\r") == std::string_view::npos) {
    line.append(text);
    return;
  }
  line += '"';
  for (char c : text) {
    if (c == '"') line += '"';
    line += c;
  }
  line += '"';
}

// A number in its shortest round-trip form (std::to_chars); NaN as "nan". Returns a view
// into `buffer`.
template <class N>
  requires std::integral<N> || std::floating_point<N>
std::string_view format_number(N value, char (&buffer)[32]) {
  if constexpr (std::floating_point<N>) {
    if (std::isnan(value)) return "nan";
  }
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string_view(buffer, static_cast<size_t>(result.ptr - buffer));
}

// The cells of one row whose width or emptiness is data (CsvTable::row_cells).
class CsvRow {
 public:
  CsvRow& add(std::string_view text) { cells_.emplace_back(text); return *this; }
  CsvRow& add(const char* text) { return add(std::string_view(text)); }
  CsvRow& add(const std::string& text) { return add(std::string_view(text)); }
  CsvRow& add(bool value) { return add(std::string_view(value ? "1" : "0")); }
  template <class N>
    requires std::integral<N> || std::floating_point<N>
  CsvRow& add(N value) {
    char buffer[32];
    return add(format_number(value, buffer));
  }
  CsvRow& empty(std::size_t count = 1) {
    cells_.insert(cells_.end(), count, std::string());
    return *this;
  }
  const std::vector<std::string>& cells() const { return cells_; }

 private:
  std::vector<std::string> cells_;
};

// One CSV file: a header line of column names, then rows of exactly that many cells.
class CsvTable {
 public:
  CsvTable(const std::filesystem::path& path, std::vector<std::string> columns);

  template <class... Cells>
  void row(const Cells&... cells) {
    if (sizeof...(Cells) != columns_.size()) throw_width(sizeof...(Cells));
    line_.clear();
    (append(cells), ...);
    line_.back() = '\n';
    out_ << line_;
  }
  // A row given as a list of already formatted cells (for tables whose width is data).
  void row_cells(const std::vector<std::string>& cells);
  // @throws std::runtime_error naming the file and the system's reason (a full disk) when what
  // was written so far could not be.
  void flush();
  const std::vector<std::string>& columns() const { return columns_; }

 private:
  [[noreturn]] void throw_width(size_t got) const;
  void append(std::string_view text) {
    append_csv_cell(line_, text);
    line_ += ',';
  }
  void append(const std::string& text) { append(std::string_view(text)); }
  void append(const char* text) { append(std::string_view(text)); }
  void append(bool value) { append(std::string_view(value ? "1" : "0")); }
  template <class N>
    requires std::integral<N> || std::floating_point<N>
  void append(N value) {
    char buffer[32];
    append(format_number(value, buffer));
  }

  std::filesystem::path path_;
  std::vector<std::string> columns_;
  std::ofstream out_;
  std::string line_;
};

// The tables of one run, flushed together every simulated second and on demand.
class RunRecorder {
 public:
  explicit RunRecorder(std::filesystem::path run_dir);
  ~RunRecorder();
  RunRecorder(const RunRecorder&) = delete;
  RunRecorder& operator=(const RunRecorder&) = delete;

  // Opens (creates) run_dir/<name>.csv with these columns; the same name twice is an error.
  CsvTable& table(const std::string& name, std::vector<std::string> columns);
  // Call with the simulated time of every tick: flushes when a whole second has passed.
  void on_time(double t_s);
  // Flushes every table now (after a fault, before an exit).
  void flush();
  const std::filesystem::path& run_dir() const { return run_dir_; }

 private:
  std::filesystem::path run_dir_;
  std::map<std::string, std::unique_ptr<CsvTable>> tables_;
  int64_t flushed_second_ = -1;
};

}  // namespace shoal
