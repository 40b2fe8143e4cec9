// Helpers shared by the fuzz targets: read typed values from the fuzzer's bytes, and fail loudly when a
// module keeps a non-finite state (the property every message-facing entry point must hold).
#pragma once
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace dr_fuzz {

class Bytes {
 public:
  Bytes(const uint8_t* d, size_t n) : d_(d), n_(n) {}
  bool empty() const { return i_ >= n_; }
  uint8_t byte() { return i_ < n_ ? d_[i_++] : 0; }
  // A double from 8 raw bytes (any bit pattern: NaN, inf, denormals, huge), or a "tame" value.
  double number() {
    if (byte() & 1) {  // tame: a value a real message might carry, -128 .. 128 in 1/256 steps
      const int16_t v = static_cast<int16_t>(byte() | (byte() << 8));
      return v / 256.0;
    }
    double v = 0;
    uint8_t raw[8] = {};
    for (auto& b : raw) b = byte();
    std::memcpy(&v, raw, 8);
    return v;
  }
  std::string rest() {
    std::string s(reinterpret_cast<const char*>(d_ + i_), n_ - i_);
    i_ = n_;
    return s;
  }

 private:
  const uint8_t* d_;
  size_t n_, i_ = 0;
};

[[noreturn]] inline void failure(const char* what) {
  std::fprintf(stderr, "fuzz property violated: %s\n", what);
  std::abort();
}
#define DR_FUZZ_REQUIRE(cond) \
  do {                        \
    if (!(cond)) dr_fuzz::failure(#cond); \
  } while (0)

}  // namespace dr_fuzz
