// libFuzzer target for the protocol decoder. Built with clang only (IBVS_BUILD_FUZZERS=ON);
// run by scripts/fuzz.
#include <cstddef>
#include <cstdint>

#include "decoder_fuzz_body.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ibvs::test::fuzz_decoder_once(data, size);
  return 0;
}
