// The OpenSim Storage (.sto/.mot) reader: round trip with our writer, the
// header forms OpenSim and SIMM write, and an error naming the line for each
// kind of malformed input.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <trunkfes/io/atomic_file.hpp>
#include <trunkfes/io/storage.hpp>
#include <trunkfes/model/error.hpp>
#include <trunkfes/model/units.hpp>

namespace trunkfes {
namespace {

std::string error_of(const std::string& text) {
  try {
    read_storage_string(text, "motion.mot");
  } catch (const ModelFileError& e) {
    return e.what();
  }
  return "no error";
}

TEST(StorageReader, RoundTripsWhatTheStudyWrites) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  std::vector<std::vector<double>> rows(25, std::vector<double>(4));
  for (auto& r : rows)
    for (auto& v : r) v = u(rng);
  const std::vector<std::string> cols{"time", "trunk_pitch", "trunk roll", "ES"};
  const StorageTable t = read_storage_string(storage_text("excitations", cols, rows, AngleUnit::Degrees), "x.sto");
  EXPECT_EQ(t.name, "excitations");
  EXPECT_TRUE(t.in_degrees);
  EXPECT_EQ(t.columns, cols);  // a label with a space survives tab separation
  ASSERT_EQ(t.rows.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < 4; ++j) EXPECT_NEAR(t.rows[i][j], rows[i][j], 1e-9 * std::abs(rows[i][j])) << i << "," << j;
  EXPECT_EQ(t.find_column("ES"), 3);
  EXPECT_EQ(t.find_column("es"), -1);
}

// Whatever reaches a writer, a name or label that would break the header is refused, never written.
TEST(StorageWriter, RefusesControlCharactersInTheHeader) {
  const std::vector<std::vector<double>> rows{{0.0, 1.0}};
  EXPECT_THROW(storage_text("two\nlines", {"time", "a"}, rows, AngleUnit::Degrees), OutputError);
  EXPECT_THROW(storage_text("name", {"time", "a\tb"}, rows, AngleUnit::Degrees), OutputError);
  EXPECT_NO_THROW(storage_text("name with spaces", {"time", "a b"}, rows, AngleUnit::Degrees));
}

TEST(StorageReader, ReadsOpenSimAndSimmHeaders) {
  // OpenSim 4 layout with extra header lines (kept out of the result) and a blank line.
  const StorageTable a = read_storage_string(
      "Coordinates\nversion=1\nnRows=2\nnColumns=3\ninDegrees=no\n\nUnits are S.I.\nendheader\n"
      "time\tlumbar_flex\tpelvis_tilt\n0\t0.1\t-0.2\n0.01\t0.2\t-0.3\n",
      "a.mot");
  EXPECT_FALSE(a.in_degrees);
  EXPECT_TRUE(a.units_declared);
  ASSERT_EQ(a.rows.size(), 2u);
  EXPECT_DOUBLE_EQ(a.rows[1][1], 0.2);
  EXPECT_DOUBLE_EQ(a.rows[1][2], -0.3);
  // SIMM-era: "datarows N", space separated.
  const StorageTable b = read_storage_string(
      "name motion\ndatacolumns 2\ndatarows 3\nrange 0 1\nendheader\ntime   hip_flexion\n0 10\n0.5 20\n1 30.5\n", "b.mot");
  ASSERT_EQ(b.columns.size(), 2u);
  EXPECT_EQ(b.columns[1], "hip_flexion");
  EXPECT_DOUBLE_EQ(b.rows[2][1], 30.5);
  EXPECT_FALSE(b.units_declared);  // no inDegrees line: the unit is not known (not "radians")
}

TEST(StorageReader, MalformedInputNamesTheLine) {
  const std::string head = "m\nversion=1\nnRows=1\nnColumns=2\ninDegrees=yes\nendheader\n";
  EXPECT_NE(error_of("time\ta\n0\t1\n").find("no 'endheader'"), std::string::npos);
  EXPECT_NE(error_of(head + "time\ta\n0\tabc\n").find("motion.mot:8: column 'a': expected a finite number, got 'abc'"),
            std::string::npos);
  EXPECT_NE(error_of(head + "time\ta\n0\tnan\n").find("motion.mot:8:"), std::string::npos);
  EXPECT_NE(error_of(head + "time\ta\n0\t1\t2\n").find("motion.mot:8: row has 3 values, expected 2"), std::string::npos);
  EXPECT_NE(error_of(head + "time\ttime\n0\t1\n").find("'time' appears twice"), std::string::npos);
  EXPECT_NE(error_of(head + "time\ta\tb\n0\t1\t2\n").find("nColumns=2 but the label line has 3"), std::string::npos);
  EXPECT_NE(error_of(head + "time\ta\n0\t1\n1\t2\n").find("nRows=1 but the file has 2 data rows"), std::string::npos);
  EXPECT_NE(error_of(head + "time\ta\n").find("no data rows"), std::string::npos);
  EXPECT_NE(error_of("m\nnRows=-3\nendheader\ntime\n0\n").find("motion.mot:2: header 'nRows' expects a non-negative integer"),
            std::string::npos);
  EXPECT_NE(error_of("m\ninDegrees=maybe\nendheader\ntime\n0\n").find("motion.mot:2: header 'inDegrees' expects yes or no"),
            std::string::npos);
  EXPECT_NE(error_of(head).find("column labels"), std::string::npos);
  try {
    read_storage_file("/nonexistent/folder/walk.mot");
    FAIL() << "no error";
  } catch (const ModelFileError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/folder/walk.mot: cannot open"), std::string::npos);
  }
}

// Numbers in files without artefacts. The shortest round trip, no sign on zero.
TEST(Numbers, ShortestRoundTripAndNoNegativeZero) {
  EXPECT_EQ(format_number(-0.0), "0");
  EXPECT_EQ(format_number(0.0), "0");
  EXPECT_EQ(format_number(0.1), "0.1");
  EXPECT_EQ(format_number(-2.5e-17), "-2.5e-17");
  EXPECT_EQ(format_number(1.0 / 3.0), "0.3333333333333333");
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uni(-1e3, 1e3);
  for (int i = 0; i < 10000; ++i) {
    const double v = uni(rng);
    EXPECT_EQ(std::stod(format_number(v)), v);
  }
}

// Degrees for output: what was read comes back as read; anything else still converts back exactly.
TEST(Numbers, DegreesOfRadiansComeBackAsRead) {
  EXPECT_EQ(7.6085 * kDeg * kDegPerRad, 7.608499999999999);  // what plain conversion gives
  EXPECT_EQ(degrees_of(7.6085 * kDeg), 7.6085);
  EXPECT_EQ(degrees_of(-16.0 * kDeg), -16.0);
  EXPECT_EQ(std::signbit(degrees_of(-0.0)), false);
  EXPECT_TRUE(std::isnan(degrees_of(std::nan(""))));
  std::mt19937_64 rng(5);
  for (int i = 0; i < 10000; ++i) {
    const double given = static_cast<double>(static_cast<long>(rng() % 2000001) - 1000000) / 10000.0;  // 4 decimals
    EXPECT_EQ(degrees_of(given * kDeg), given) << given;
    const double rad = std::uniform_real_distribution<double>(-3.0, 3.0)(rng);
    const double d = degrees_of(rad);
    EXPECT_NEAR(d, rad * kDegPerRad, 1e-12);
    if (d * kDeg != rad) {
      EXPECT_EQ(d, rad * kDegPerRad);  // no decimal converts back: the plain product
    }
  }
}

}  // namespace
}  // namespace trunkfes
