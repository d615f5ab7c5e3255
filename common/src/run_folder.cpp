#include "shoal/common/run_folder.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <chrono>
#include <ctime>
#include <fstream>
#include <stdexcept>

namespace shoal {
namespace {

std::string utc_now(const char* format) {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buffer[64];
  std::strftime(buffer, sizeof buffer, format, &tm);
  return buffer;
}

std::string host_name() {
  char buffer[256] = {};
  if (::gethostname(buffer, sizeof buffer - 1) != 0) return "unknown";
  return buffer;
}

}  // namespace

std::string utc_now_iso8601() { return utc_now("%Y-%m-%dT%H:%M:%SZ"); }
std::string utc_now_stamp() { return utc_now("%Y%m%d-%H%M%S"); }

void write_file_atomically(const std::filesystem::path& path, const std::string& text) {
  std::string temp_name = path.filename().string();
  temp_name.insert(0, 1, '.');
  temp_name.append(".tmp");
  const auto temp = path.parent_path() / temp_name;
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + temp.string() + ": " + std::strerror(errno));
  }
  std::filesystem::rename(temp, path);
}

RunFolder::RunFolder(std::filesystem::path path, nlohmann::json manifest)
    : path_(std::move(path)), manifest_(std::move(manifest)) {}

RunFolder RunFolder::create(const std::filesystem::path& base, const std::string& name, uint64_t seed,
                            const std::vector<std::string>& command_line) {
  const std::string stem = utc_now_stamp() + "-" + name + "-s" + std::to_string(seed);
  std::filesystem::create_directories(base);
  std::filesystem::path dir = base / stem;
  for (int n = 2; !std::filesystem::create_directory(dir); ++n) dir = base / (stem + "-" + std::to_string(n));
  nlohmann::json manifest = {
      {"shoal_version", SHOAL_VERSION},
      {"scenario", name},
      {"seed", seed},
      {"command_line", command_line},
      {"host", host_name()},
      {"started", utc_now_iso8601()},
      {"finished", false},
  };
  RunFolder folder(dir, std::move(manifest));
  folder.save();
  return folder;
}

RunFolder RunFolder::open(const std::filesystem::path& dir) {
  std::ifstream in(dir / "manifest.json");
  if (!in) throw std::runtime_error(dir.string() + " is not a run folder: no manifest.json");
  nlohmann::json manifest;
  try {
    manifest = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error((dir / "manifest.json").string() + " is not valid JSON: " + e.what());
  }
  return RunFolder(dir, std::move(manifest));
}

void RunFolder::save() const { write_file_atomically(path_ / "manifest.json", manifest_.dump(2) + "\n"); }

void RunFolder::mark_finished(bool success) {
  manifest_["finished"] = true;
  manifest_["success"] = success;
  // A run that said when its processes ended keeps that time (the report showed it).
  if (!manifest_.contains("ended")) manifest_["ended"] = utc_now_iso8601();
  save();
}

std::string run_folder_identity(const std::filesystem::path& dir) {
  std::error_code error;
  const std::filesystem::path absolute = std::filesystem::absolute(dir, error);
  if (error) return dir.lexically_normal().string();
  const std::filesystem::path canonical = std::filesystem::weakly_canonical(absolute, error);
  return (error ? absolute : canonical).lexically_normal().string();
}

}  // namespace shoal
