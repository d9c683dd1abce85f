// libFuzzer target for the .osim reader: any input either loads (and then a
// pose is evaluated on it) or raises ModelFileError. Build:
//   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DTRUNKFES_FUZZ=ON -DTRUNKFES_TESTS=OFF
//   cmake --build build-fuzz --target fuzz_osim_reader
//   ./build-fuzz/fuzz_osim_reader -max_total_time=60 fuzz/corpus
#include <cstddef>
#include <cstdint>
#include <string>

#include "modelfile/osim_reader.hpp"
#include "statics/statics.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const trunkfes::Model m = trunkfes::read_osim_string(text, "fuzz.osim");
    if (m.coordinates.size() > 200 || m.muscles.size() > 2000) return 0;
    trunkfes::PoseWorkspace ws = trunkfes::make_pose_workspace(m);
    trunkfes::evaluate_pose(m, ws);
  } catch (const trunkfes::ModelFileError&) {
  }
  return 0;
}
