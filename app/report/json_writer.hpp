#pragma once
// A small streaming JSON writer for the run report (written after the loop, so it may allocate).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace strider::app {

class JsonWriter {
 public:
  explicit JsonWriter(std::FILE* out) : out_(out) {}

  void begin_object(const char* key = nullptr) { open(key, '{'); }
  void end_object() { close('}'); }
  void begin_array(const char* key = nullptr) { open(key, '['); }
  void end_array() { close(']'); }

  void field(const char* key, const std::string& v) {
    prefix(key);
    write_string(v);
  }
  void field(const char* key, const char* v) { field(key, std::string(v)); }
  void field(const char* key, bool v) {
    prefix(key);
    std::fputs(v ? "true" : "false", out_);
  }
  void field(const char* key, double v) {
    prefix(key);
    if (std::isfinite(v)) {
      std::fprintf(out_, "%.6g", v);
    } else {
      std::fputs("null", out_);  // JSON has no NaN / inf
    }
  }
  void field(const char* key, std::uint64_t v) {
    prefix(key);
    std::fprintf(out_, "%llu", static_cast<unsigned long long>(v));
  }
  void field(const char* key, std::int64_t v) {
    prefix(key);
    std::fprintf(out_, "%lld", static_cast<long long>(v));
  }
  void field(const char* key, int v) { field(key, static_cast<std::int64_t>(v)); }
  void field(const char* key, unsigned v) { field(key, static_cast<std::uint64_t>(v)); }
  // A short list of numbers on one line, e.g. a pose [x, y, yaw].
  void numbers(const double* v, std::size_t n) {
    prefix(nullptr);
    std::fputc('[', out_);
    for (std::size_t i = 0; i < n; ++i) {
      if (i > 0) std::fputs(", ", out_);
      if (std::isfinite(v[i])) {
        std::fprintf(out_, "%.4f", v[i]);
      } else {
        std::fputs("null", out_);
      }
    }
    std::fputc(']', out_);
  }
  void finish() { std::fputc('\n', out_); }

 private:
  void open(const char* key, char c) {
    prefix(key);
    std::fputc(c, out_);
    first_.push_back(true);
  }
  void close(char c) {
    first_.pop_back();
    newline();
    std::fputc(c, out_);
  }
  void prefix(const char* key) {
    if (!first_.empty()) {
      if (!first_.back()) std::fputc(',', out_);
      first_.back() = false;
      newline();
    }
    if (key != nullptr) {
      write_string(key);
      std::fputs(": ", out_);
    }
  }
  void newline() {
    std::fputc('\n', out_);
    for (std::size_t i = 0; i < first_.size(); ++i) std::fputs("  ", out_);
  }
  void write_string(const std::string& s) {
    std::fputc('"', out_);
    for (const char ch : s) {
      const auto c = static_cast<unsigned char>(ch);
      if (c == '"' || c == '\\') {
        std::fputc('\\', out_);
        std::fputc(ch, out_);
      } else if (c < 0x20) {
        std::fprintf(out_, "\\u%04x", c);
      } else {
        std::fputc(ch, out_);
      }
    }
    std::fputc('"', out_);
  }

  std::FILE* out_;
  std::vector<bool> first_;
};

}  // namespace strider::app
