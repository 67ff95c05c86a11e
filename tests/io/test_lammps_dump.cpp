// LAMMPS dump reader (io/lammps_dump.h) on hostile input: the inputs fuzz_dump found, each
// reduced to the bytes that matter. Each must be refused with an InputError naming the file and
// line, never a crash, a foreign exception or a huge allocation.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "io/lammps_dump.h"

namespace drumsim {
namespace {

// The InputError message for reading `text` as "fuzz.dump", or "(no error)".
std::string error_of(const std::string& text) {
  std::istringstream in(text);
  try {
    read_lammps_dump(in, "fuzz.dump", [](const Frame&) {});
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

constexpr const char* kHead = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n";

TEST(LammpsDumpStream, ReadsWhatThePathApiReads) {
  std::istringstream in(std::string(kHead) +
                        "2\nITEM: ATOMS id x y z radius\n9 1 2 3 0.5\n4 4 5 6 0.25\n");
  std::vector<Frame> frames;
  read_lammps_dump(in, "s.dump", [&](const Frame& f) { frames.push_back(f); });
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].id, (std::vector<int>{4, 9}));
  EXPECT_EQ(frames[0].pos, (std::vector<double>{4, 5, 6, 1, 2, 3}));
}

// fuzz_dump finding 1: NUMBER OF ATOMS 8198552943674207914 made the reader reserve that many
// rows (std::length_error out of vector::reserve, an uncaught foreign exception).
TEST(LammpsDumpStream, AtomCountBeyondIntIsRefused) {
  const std::string msg =
      error_of(std::string(kHead) + "8198552943674207914\nITEM: ATOMS id x y z radius\n");
  EXPECT_NE(msg.find("fuzz.dump:4:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("more than the reader supports"), std::string::npos) << msg;
}

// The same finding below the limit: 2e9 atoms announced, one row given. Reserving for the count
// would ask for ~64 GB; the reader must only fail at the missing second row.
TEST(LammpsDumpStream, HugeAtomCountInAShortFileAllocatesNothing) {
  const std::string msg =
      error_of(std::string(kHead) + "2000000000\nITEM: ATOMS id x y z radius\n1 0 0 0 0.5\n");
  EXPECT_NE(msg.find("fuzz.dump:6:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("file ends where an atom row (2000000000 expected)"), std::string::npos)
      << msg;
}

// fuzz_dump finding 2: a scaled coordinate of 1e308 in a box 4 long gave an infinite position
// in a frame the reader accepted. An overflowing box (hi - lo) is refused the same way.
TEST(LammpsDumpStream, ScaledCoordinateThatOverflowsIsRefused) {
  const std::string box = "ITEM: BOX BOUNDS pp pp pp\n-1 1\n0 4\n2 3\n";
  const std::string msg = error_of(std::string(kHead) + "1\n" + box +
                                   "ITEM: ATOMS id xs ys zs radius\n3 0.5 1e308 1 0.1\n");
  EXPECT_NE(msg.find("fuzz.dump:10:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("column 'ys': scaled by the box, the position is not finite"),
            std::string::npos)
      << msg;
  const std::string wide = error_of(std::string(kHead) +
                                    "1\nITEM: BOX BOUNDS pp pp pp\n-1 1\n-1e308 1e308\n2 3\n");
  EXPECT_NE(wide.find("fuzz.dump:7: box bounds: hi - lo is not finite"), std::string::npos)
      << wide;
}

}  // namespace
}  // namespace drumsim
