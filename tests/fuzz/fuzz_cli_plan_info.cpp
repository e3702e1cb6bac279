// `lazo plan-info` on arbitrary bytes: the whole decode-and-report path of host/cli/cmd_plan.cpp
// for both formats (lazo native via core decode_plan, and the LABOSAT1 file of labosat-v1
// words, whose reader lives only in cmd_plan.cpp), table and JSON output (to /dev/null).
// The file is compiled into this target as it is, so the anonymous-namespace functions are
// reachable; the other CLI sources are linked (tests/fuzz/CMakeLists.txt).
// Input: byte 0 bit 0 = repair CRCs first (bit 2 clear: as a native plan, set: as a LABOSAT1
// file), bit 1 = JSON output; the rest is the file. Refusals must be InputErrors.
#include <cstdio>

#include "../../host/cli/cmd_plan.cpp"  // NOLINT: the code under test, compiled in
#include "fuzz.hpp"
#include "plan_bytes.hpp"

namespace {

void repair_labosat(std::vector<std::uint8_t>& d) {
  if (d.size() < lazo::cli::kLabosatFileHeaderBytes + lazo::cli::kLabosatFileTrailerBytes) return;
  std::memcpy(d.data(), lazo::cli::kLabosatFileMagic, 8);
  const std::size_t words =
      (d.size() - lazo::cli::kLabosatFileHeaderBytes - lazo::cli::kLabosatFileTrailerBytes) / 4;
  d.resize(lazo::cli::kLabosatFileHeaderBytes + 4 * words + lazo::cli::kLabosatFileTrailerBytes);
  lazo::put_u32_be(static_cast<std::uint32_t>(words), d.data() + 12);
  const std::size_t body = d.size() - lazo::cli::kLabosatFileTrailerBytes;
  lazo::put_u32_be(lazo::crc32(d.data(), body), d.data() + body);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (std::freopen("/dev/null", "w", stdout) == nullptr) std::abort();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  std::vector<std::uint8_t> d(data + 1, data + size);
  if ((data[0] & 1u) != 0) {
    if ((data[0] & 4u) != 0) repair_labosat(d);
    else lazo::fuzz::repair_native(d);
  }
  lazo::cli::InfoArgs args;
  args.file = "fuzz.plan";
  args.format = (data[0] & 2u) != 0 ? "json" : "table";
  lazo::fuzz::accepts([&] {
    // run_info's dispatch, on bytes instead of a file
    if (d.size() >= 8 && std::memcmp(d.data(), lazo::kPlanMagic, 8) == 0)
      lazo::cli::info_native(d, args);
    else if (d.size() >= 8 && std::memcmp(d.data(), lazo::cli::kLabosatFileMagic, 8) == 0)
      lazo::cli::info_labosat(d, args);
  });
  return 0;
}
