#include "execution/run_log.h"

#include <cerrno>
#include <cmath>
#include <cstring>

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace saki::execution {
namespace {

std::string Number(double v) {
  if (!std::isfinite(v)) return "null";  // JSON has no NaN or infinity
  return nlohmann::json(v).dump();
}

}  // namespace

LogRecord::LogRecord(std::string_view type, double time) {
  text_ = "{\"type\":";
  text_.append(nlohmann::json(std::string(type)).dump());
  text_.append(",\"time\":");
  text_.append(Number(time));
}

void LogRecord::Key(std::string_view key) {
  text_.push_back(',');
  text_.append(nlohmann::json(std::string(key)).dump());
  text_.push_back(':');
}

LogRecord& LogRecord::Add(std::string_view key, double value) {
  Key(key);
  text_ += Number(value);
  return *this;
}

LogRecord& LogRecord::Add(std::string_view key, int value) {
  Key(key);
  text_ += std::to_string(value);
  return *this;
}

LogRecord& LogRecord::Add(std::string_view key, bool value) {
  Key(key);
  text_ += value ? "true" : "false";
  return *this;
}

LogRecord& LogRecord::Add(std::string_view key, std::string_view value) {
  Key(key);
  text_ += nlohmann::json(std::string(value)).dump();
  return *this;
}

LogRecord& LogRecord::Add(std::string_view key, const Eigen::VectorXd& values) {
  Key(key);
  text_ += "[";
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    if (i > 0) text_.push_back(',');
    text_.append(Number(values[i]));
  }
  text_ += "]";
  return *this;
}

RunLog::RunLog(const std::filesystem::path& file) : file_(file) {
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  f_ = std::fopen(file.c_str(), "w");
  SAKI_THROW_UNLESS(f_ != nullptr,
                    file.string() + ": cannot write the run log: " + std::strerror(errno));
}

RunLog::~RunLog() {
  if (f_) std::fclose(f_);
}

void RunLog::Write(const LogRecord& record) {
  const std::string line = record.text() + "}\n";
  SAKI_THROW_UNLESS(
      std::fwrite(line.data(), 1, line.size(), f_) == line.size() && std::fflush(f_) == 0,
      file_.string() + ": writing the run log failed: " + std::strerror(errno));
  ++records_;
}

}  // namespace saki::execution
