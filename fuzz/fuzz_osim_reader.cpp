// libFuzzer target for the .osim reader and writer: any input either loads
// (and then a pose is evaluated on it, and the model written and read back
// must give the same lengths) or raises ModelFileError. Build:
//   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DTRUNKFES_FUZZ=ON -DTRUNKFES_TESTS=OFF
//   cmake --build build-fuzz --target fuzz_osim_reader
//   ./build-fuzz/fuzz_osim_reader -max_total_time=60 fuzz/corpus
#include <cstddef>
#include <cstdint>
#include <string>

#include <cmath>

#include <trunkfes/io/osim_reader.hpp>
#include <trunkfes/io/osim_writer.hpp>
#include <trunkfes/statics/statics.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const trunkfes::Model m = trunkfes::read_osim_string(text, "fuzz.osim");
    if (m.coordinates.size() > 200 || m.muscles.size() > 2000) return 0;
    trunkfes::PoseWorkspace ws = trunkfes::make_pose_workspace(m);
    trunkfes::evaluate_pose(m, ws);
    // Whatever the reader accepts, the writer writes and the reader reads back the same.
    const trunkfes::Model back = trunkfes::read_osim_string(trunkfes::osim_text(m, "fuzz"), "written.osim");
    if (back.bodies.size() != m.bodies.size() || back.muscles.size() != m.muscles.size() ||
        back.coordinates.size() != m.coordinates.size() || back.couplers.size() != m.couplers.size())
      __builtin_trap();
    trunkfes::PoseWorkspace wb = trunkfes::make_pose_workspace(back);
    for (std::size_t k = 0; k < m.coordinates.size(); ++k) wb.kin.q[back.find_coordinate(m.coordinates[k].name)] = ws.kin.q[k];
    trunkfes::evaluate_pose(back, wb);
    for (std::size_t i = 0; i < m.muscles.size(); ++i) {
      const double a = ws.geometry.length[i], b = wb.geometry.length[back.find_muscle(m.muscles[i].name)];
      if (std::isfinite(a) && !(std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(a)))) __builtin_trap();
    }
  } catch (const trunkfes::ModelFileError&) {
  }
  return 0;
}
