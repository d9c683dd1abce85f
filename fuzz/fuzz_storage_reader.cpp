// libFuzzer target for the .sto/.mot reader: any input either reads into a
// rectangular table of finite numbers or raises ModelFileError. Build as for
// fuzz_osim_reader (fuzz/fuzz_osim_reader.cpp), then
//   ./build-fuzz/fuzz_storage_reader -max_total_time=60 fuzz/corpus_storage
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <trunkfes/io/storage.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const trunkfes::StorageTable t = trunkfes::read_storage_string(text, "fuzz.mot");
    // The reader's promises: labels present, every row full and finite.
    if (t.columns.empty() || t.rows.empty()) std::abort();
    for (const auto& r : t.rows) {
      if (r.size() != t.columns.size()) std::abort();
      for (double v : r)
        if (!std::isfinite(v)) std::abort();
    }
  } catch (const trunkfes::ModelFileError&) {
  }
  return 0;
}
