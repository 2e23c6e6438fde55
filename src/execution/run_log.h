#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace saki::execution {

/// One run-log record under construction: a type, a time and named fields.
class LogRecord {
 public:
  LogRecord(std::string_view type, double time);
  LogRecord& Add(std::string_view key, double value);
  LogRecord& Add(std::string_view key, int value);
  LogRecord& Add(std::string_view key, bool value);
  LogRecord& Add(std::string_view key, std::string_view value);
  LogRecord& Add(std::string_view key, const char* value) {
    return Add(key, std::string_view(value));
  }
  LogRecord& Add(std::string_view key, const Eigen::VectorXd& values);
  /// The record as one line of JSON (no newline).
  const std::string& text() const { return text_; }

 private:
  void Key(std::string_view key);
  std::string text_;
};

/// The run log: one JSON object per line (`{"type": ..., "time": ..., ...}`), written and flushed
/// record by record, so that a run killed at any moment leaves every record before it intact.
class RunLog {
 public:
  /// Opens (truncates) `file`; throws saki::Error naming it if it cannot be written.
  explicit RunLog(const std::filesystem::path& file);
  RunLog(const RunLog&) = delete;
  RunLog& operator=(const RunLog&) = delete;
  ~RunLog();

  void Write(const LogRecord& record);
  const std::filesystem::path& file() const { return file_; }
  long records() const { return records_; }

 private:
  std::filesystem::path file_;
  std::FILE* f_ = nullptr;
  long records_ = 0;
};

}  // namespace saki::execution
