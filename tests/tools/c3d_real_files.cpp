// C3D reading on the 65 real C3D files of shared/data/real-marker-files (written by Vicon, Motion
// Analysis, Qualisys, BTS, OptiTrack, PhaseSpace, NDI, Codamotion, MotionMonitor, BKIN, py-c3d,
// ...): every file is either read with the frames, points, rate, units, first frame and storage
// it really holds (one row each in the table below; header values from SOURCES.md, corrected
// where the data section says otherwise), or refused naming the file and the reason. Sample
// coordinates were decoded by hand (python struct on the raw bytes at data_start + frame x
// frame_bytes + point x 16). Without the shared data (a fresh clone) the cases on it report
// Skipped, naming the folder (shared_data.h); those on the copies in tests/data/real-c3d run.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "c3d.h"
#include "shared_data.h"
#include "take_io.h"
#include "temp_dir.h"

using romface::tools::C3dInfo;
using romface::tools::C3dReadOptions;
using romface::tools::LengthUnit;
using romface::tools::Take;
using romface::tools::TakeError;
using P = romface::tools::C3dInfo::Processor;

namespace {

const std::string kSet = romface_test::shared_data_dir() + "/real-marker-files/c3d/";
const std::string kCopies = std::string(ROMFACE_TEST_DATA_DIR) + "/real-c3d/";


struct Read {
  const char* file;
  std::size_t frames;
  std::size_t points;
  double rate_hz;
  const char* units;
  long first_frame;
  const char* first_label;
  bool float_storage;
  P processor;
  const char* warning;  // a substring of one warning ("" when the file reads without any)
};

// clang-format off
const Read kReads[] = {
  {"btk_561xxa01_anonym_Elite.C3D", 361, 34, 100, "mm", 1, "r should", true, P::intel, "no POINT:RATE; the header's rate 100 Hz is used"},
  {"btk_ADemo1_rewrite_c3d_pc_float.c3d", 512, 24, 200, "mm", 1, "L.Sac.Wand", true, P::intel, ""},
  {"btk_ADemo1_rewrite_c3d_pc_integer.c3d", 512, 24, 200, "mm", 1, "L.Sac.Wand", false, P::intel, ""},
  {"btk_Analysis.c3d", 101, 24, 100, "mm", 1, "LPelvisAngles", true, P::dec, "2 point-frame(s) at exactly (0, 0, 0)"},
  {"btk_Gait_MotionAnalysis.c3d", 487, 33, 100, "mm", 1, "RSHO", false, P::dec, "duplicate labels made unique: \"RKNE\" -> \"RKNE_2\""},
  {"btk_MyCube.c3d", 1, 14, 50, "mm", 1, "PBLeiden01_1", true, P::intel, ""},
  {"btk_PiG_Calibration-FlatFoot-One.c3d", 1, 138, 100, "mm", 140, "LFHD", true, P::intel, ""},
  {"btk_Res16bits.c3d", 100, 44, 100, "mm", 1, "RTET", true, P::intel, "duplicate labels made unique"},
  {"btk_badParameterOffset.c3d", 111, 41, 250, "mm", 1, "Point    1", true, P::intel, "parameter ANALOG:UNITS at byte 1281 runs past the end of the parameter section"},
  {"btk_c3dorg_s01_Eb015pi.c3d", 450, 26, 50, "mm", 1, "RFT1", false, P::intel, ""},
  {"btk_c3dorg_s01_Eb015pr.c3d", 450, 26, 50, "mm", 1, "RFT1", true, P::intel, ""},
  {"btk_c3dorg_s01_Eb015si.c3d", 450, 26, 50, "mm", 1, "RFT1", false, P::mips, ""},
  {"btk_c3dorg_s01_Eb015sr.c3d", 450, 26, 50, "mm", 1, "RFT1", true, P::mips, ""},
  {"btk_c3dorg_s01_Eb015vi.c3d", 450, 26, 50, "mm", 1, "RFT1", false, P::dec, ""},
  {"btk_c3dorg_s01_Eb015vr.c3d", 450, 26, 50, "mm", 1, "RFT1", true, P::dec, ""},
  {"btk_c3dorg_s02_DEC_INT.C3D", 89, 36, 50, "mm", 1, "RFT1", false, P::dec, ""},
  {"btk_c3dorg_s02_Dec_real.c3d", 89, 36, 50, "mm", 1, "RFT1", true, P::dec, ""},
  {"btk_c3dorg_s02_pc_int.c3d", 89, 36, 50, "mm", 1, "RFT1", false, P::intel, ""},
  {"btk_c3dorg_s02_pc_real.c3d", 89, 36, 50, "mm", 1, "RFT1", true, P::intel, ""},
  {"btk_c3dorg_s02_sgi_int.c3d", 89, 36, 50, "mm", 1, "RFT1", false, P::mips, "impossible next-record offset, first LABELS at byte 5421 (offset 16129)"},
  {"btk_c3dorg_s02_sgi_real.c3d", 89, 36, 50, "mm", 1, "RFT1", true, P::mips, "impossible next-record offset, first LABELS at byte 5421 (offset 16129)"},
  {"btk_c3dorg_s04_sub_labels.c3d", 333, 114, 60, "mm", 1, "C7", false, P::dec, "1062 point-frame(s) at exactly (0, 0, 0)"},
  {"btk_c3dorg_s06_MACsample.c3d", 180, 33, 60, "mm", 1, "RSHO", false, P::mips, "POINT:SCALE is 0.02154115401 but the header says 0.05511363968; POINT:SCALE is used"},
  {"btk_c3dorg_s08_TESTAPI.c3d", 450, 26, 50, "mm", 1, "RFT1", false, P::intel, ""},
  {"btk_c3dorg_s08_TESTBPI.c3d", 450, 26, 50, "mm", 1, "RFT1", false, P::intel, ""},
  {"btk_c3dorg_s08_TESTCPI.c3d", 450, 26, 50, "mm", 1, "RFT1", false, P::intel, ""},
  {"btk_c3dorg_s08_TESTDPI.c3d", 450, 26, 50, "mm", 1, "RFT1", false, P::intel, ""},
  {"btk_c3dorg_s09_PlugInC3D.c3d", 281, 86, 60, "mm", 1, "RKNE", false, P::dec, "1254 point-frame(s) at exactly (0, 0, 0)"},
  {"btk_c3dorg_s10_TYPE-2.C3D", 199, 13, 60, "mm", 1, "H", false, P::dec, "9 parameter(s) of undeclared group id 7 ignored"},
  {"btk_c3dorg_s10_TYPE-4.C3D", 199, 13, 60, "mm", 1, "H", false, P::dec, "9 parameter(s) of undeclared group id 7 ignored"},
  {"btk_c3dorg_s13_Dance.c3d", 499, 40, 65.0533, "mm", 1, "Channel101", true, P::intel, "POINT:DATA_START is 0 but the header says block 8; the header's is used"},
  {"btk_c3dorg_s13_golfswing.c3d", 514, 29, 107.527, "mm", 1, "Channel103", true, P::intel, "parameters run past the 3 parameter block(s) the section declares"},
  {"btk_c3dorg_s18_bad_parameter_section.c3d", 332, 45, 120, "mm", 1, "P1", false, P::intel, "impossible next-record offset"},
  {"btk_c3dorg_s20_phasespace_sample.c3d", 701, 40, 30, "mm", 1, "Point1", true, P::intel, "the parameter section holds no groups"},
  {"btk_c3dorg_s21_sample21.c3d", 574, 14, 60, "mm", 1, "LASI", false, P::dec, "duplicate labels made unique"},
  {"btk_c3dorg_s22_BKINtechnologies.c3d", 5065, 2, 1000, "m", 1, "Right_Hand", true, P::intel, ""},
  {"btk_c3dorg_s24_MotionMonitorC3D.c3d", 840, 8, 140, "m", 1, "Point1", true, P::intel, "the header says 16 analog samples per frame, but the data section's size fits 112"},
  {"btk_c3dorg_s28_dynamic.C3D", 296, 34, 100, "mm", 1, "r should", true, P::intel, "no POINT:UNITS; read as mm"},
  {"btk_c3dorg_s28_standing.C3D", 200, 38, 100, "mm", 1, "r should", true, P::intel, "no POINT:SCALE; the header's scale -1 is used"},
  {"btk_c3dorg_s28_type1.C3D", 296, 28, 100, "mm", 1, "RASI", true, P::intel, ""},
  {"btk_mocap36_OptiTrack.c3d", 1380, 36, 100, "mm", 1, "Skeleton_Hip2", true, P::intel, ""},
  {"btk_parameterOverflow.c3d", 101, 142, 100, "mm", 1, "LFHD", true, P::dec, "parameters run past the 46 parameter block(s) the section declares"},
  {"btk_unicode_\xd0\xbe\xd0\xbd\xd0\xbe \xd0\xbc\xd0\xbd\xd0\xb5 \xd0\xbd\xd0\xb5 \xd0\xb2\xd1\x80\xd0\xb5\xd0\xb4\xd0\xb8\xd1\x82.c3d", 237, 27, 250, "mm", 91, "RASI", true, P::intel, ""},
  {"c3dorg_s00_IST_Static Pose.c3d", 120, 30, 60, "m", 1, "ROFF", true, P::intel, ""},
  {"c3dorg_s00_MAC_Sample_Jump2.c3d", 264, 51, 120, "mm", 1, "THEA", true, P::intel, "duplicate labels made unique"},
  {"c3dorg_s00_MAC_Walk1.c3d", 151, 49, 60, "mm", 1, "THEA", true, P::intel, "duplicate labels made unique"},
  {"c3dorg_s00_NexGen_test1.c3d", 721, 40, 128, "m", 1, "C7", true, P::intel, ""},
  {"c3dorg_s00_Vicon_pyCGM2 lower limb CGM24 Walking01.c3d", 493, 171, 100, "mm", 63, "PELO", true, P::intel, ""},
  {"ezc3d_BTS.c3d", 675, 22, 100, "mm", 1, "c7", true, P::intel, ""},
  {"ezc3d_FP_Type3.c3d", 2, 34, 250, "mm", 1166, "LPSIS", true, P::intel, ""},
  {"ezc3d_Optotrak.c3d", 29, 54, 30, "mm", 1, "Marker_1", true, P::intel, "the data section holds 29 whole frame(s) but the file declares 1149; the 29 present are read"},
  {"ezc3d_Qualisys.c3d", 340, 55, 200, "mm", 705, "L_IAS", true, P::intel, ""},
  {"ezc3d_Vicon.c3d", 580, 51, 100, "mm", 1, "boite:gauche_ext", true, P::intel, "several subjects (boite, Daphnee)"},
  {"ezc3d_read_NOTworking2.c3d", 670, 23, 25, "mm", 0, "LFHD", false, P::dec, "POINT:DATA_START is 0 but the header says block 5"},
  {"ktk_duplicate_labels.c3d", 1050, 48, 100, "mm", 1, "T8", true, P::intel, "duplicate labels made unique"},
  {"ktk_kinematics_racing_probing_acromion_R.c3d", 140, 41, 69.5, "m", 1, "Probe1", true, P::intel, ""},
  {"ktk_kinematics_tennis_serve_2players.c3d", 599, 78, 50, "m", 52, "Derrick:C7", true, P::intel, "several subjects (Derrick, Viktor)"},
  {"ktk_kinematics_tennis_serve_nan.c3d", 1092, 39, 50, "m", 1, "C7", true, P::intel, ""},
  {"osimcore_test_walking.c3d", 806, 40, 250, "mm", 1, "C7", true, P::intel, ""},
  {"osimcore_walking2.c3d", 1249, 44, 250, "mm", 1, "RTH1", true, P::intel, ""},
  {"pyc3d_my-looped-motion.c3d", 900, 26, 50, "mm", 1, "RFT1", false, P::intel, "452 point-frame(s) at exactly (0, 0, 0) with a valid residual read as missing"},
};

struct Refused {
  const char* file;
  const char* message;  // the whole message after "file: "
};

const Refused kRefused[] = {
  {"btk_1123x01EMG.c3d", "no 3D points (the header and POINT:USED say 0): the file holds only analog data (8 channels)"},
  {"btk_Empty.c3d", "empty file (0 bytes)"},
  {"ezc3d_C3DRotationExample.c3d", "no 3D points (the header and POINT:USED say 0): it holds a ROTATION group (segment rotations, not markers)"},
  {"ezc3d_Kistler.c3d", "no 3D points (the header and POINT:USED say 0): the file holds only analog data (16 channels)"},
};
// clang-format on

bool has_warning(const Take& take, const std::string& text) {
  for (const std::string& w : take.warnings)
    if (w.find(text) != std::string::npos) return true;
  return false;
}

Take load(const std::string& path, const C3dReadOptions& options = {}, C3dInfo* info = nullptr) {
  Take take;
  TakeError error;
  const bool ok = romface::tools::load_c3d(path, take, error, options, info);
  INFO(error.to_string());
  REQUIRE(ok);
  return take;
}

std::vector<unsigned char> bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<unsigned char>(std::istreambuf_iterator<char>(in), {});
}

const double* at(const Take& take, std::size_t frame, const char* marker) {
  const auto m = take.find_marker(marker);
  REQUIRE(m.has_value());
  return take.position(frame, *m);
}

std::size_t missing_point_frames(const Take& take) {
  std::size_t n = 0;
  for (std::size_t f = 0; f < take.frame_count(); ++f)
    for (std::size_t m = 0; m < take.marker_count(); ++m) n += take.present(f, m) ? 0 : 1;
  return n;
}

}  // namespace

TEST_CASE("every real C3D file in the set is read as it is, or refused naming the reason") {
  ROMFACE_NEEDS_SHARED_DATA(kSet);
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kSet)) files += entry.is_regular_file();
  CHECK(files == std::size(kReads) + std::size(kRefused));  // the table covers the whole set
  CHECK(files == 65);
  for (const Read& row : kReads) {
    const std::string path = kSet + row.file;
    INFO(path);
    Take take;
    TakeError error;
    C3dInfo info;
    const bool ok = romface::tools::load_c3d(path, take, error, {}, &info);
    INFO(error.to_string());
    REQUIRE(ok);
    CHECK(take.frame_count() == row.frames);
    CHECK(take.marker_count() == row.points);
    CHECK(take.data_rate_hz == Approx(row.rate_hz).epsilon(1e-5));
    CHECK(std::string(romface::tools::unit_name(take.units)) == row.units);
    CHECK(take.frame_numbers.front() == row.first_frame);
    CHECK(take.frame_numbers.back() == row.first_frame + long(row.frames) - 1);
    CHECK(take.times.front() == Approx(double(row.first_frame - 1) / take.data_rate_hz));
    CHECK(take.marker_names.front() == row.first_label);
    CHECK(info.float_storage == row.float_storage);
    CHECK(info.processor == row.processor);
    CHECK(take.positions.size() == row.frames * row.points * 3);
    for (double v : take.positions) REQUIRE(!std::isinf(v));
    if (*row.warning) {
      INFO("expected a warning containing: " << row.warning);
      for (const std::string& w : take.warnings) INFO("warning: " << w);
      CHECK(has_warning(take, row.warning));
      for (const std::string& w : take.warnings) CHECK(w.rfind(path + ": ", 0) == 0);  // names the file
    }
    // The same bytes through the in-memory parser give the same take.
    const std::vector<unsigned char> bytes = bytes_of(path);
    Take parsed;
    REQUIRE(romface::tools::parse_c3d(bytes.data(), bytes.size(), path, parsed, error));
    CHECK(parsed.marker_names == take.marker_names);
    CHECK(parsed.warnings == take.warnings);
    CHECK(std::equal(parsed.positions.begin(), parsed.positions.end(), take.positions.begin(),
                     take.positions.end(), [](double a, double b) {
                       return a == b || (std::isnan(a) && std::isnan(b));
                     }));
  }
  for (const Refused& row : kRefused) {
    const std::string path = kSet + row.file;
    Take take;
    TakeError error;
    CHECK_FALSE(romface::tools::load_c3d(path, take, error));
    CHECK(error.to_string() == path + ": " + row.message);
  }
}

TEST_CASE("one take in six encodings (c3d.org sample01, sample02) reads to the same coordinates") {
  ROMFACE_NEEDS_SHARED_DATA(kSet);
  const auto compare = [](const std::string& reference, const std::vector<std::string>& others) {
    C3dInfo ref_info;
    const Take ref = load(kSet + reference, {}, &ref_info);
    for (const std::string& other : others) {
      INFO(other);
      C3dInfo info;
      const Take take = load(kSet + other, {}, &info);
      REQUIRE(take.marker_names == ref.marker_names);
      REQUIRE(take.frame_count() == ref.frame_count());
      std::size_t compared = 0;
      double worst = 0.0;
      for (std::size_t i = 0; i < take.positions.size(); ++i) {
        const double a = ref.positions[i], b = take.positions[i];
        REQUIRE(std::isnan(a) == std::isnan(b));  // the same samples are missing
        if (std::isnan(a)) continue;
        ++compared;
        worst = std::max(worst, std::fabs(a - b));
      }
      CHECK(compared > 8000);
      if (info.float_storage) {
        CHECK(worst == 0.0);  // Intel, DEC (VAX-F) and MIPS floats decode to the same values
      } else {
        CHECK(worst <= std::fabs(info.point_scale));  // int16 within POINT:SCALE of the floats
      }
    }
  };
  compare("btk_c3dorg_s01_Eb015pr.c3d",
          {"btk_c3dorg_s01_Eb015pi.c3d", "btk_c3dorg_s01_Eb015si.c3d", "btk_c3dorg_s01_Eb015sr.c3d",
           "btk_c3dorg_s01_Eb015vi.c3d", "btk_c3dorg_s01_Eb015vr.c3d",
           // sample08: the same take with the parameter section moved (header pointers honoured)
           "btk_c3dorg_s08_TESTAPI.c3d", "btk_c3dorg_s08_TESTBPI.c3d", "btk_c3dorg_s08_TESTCPI.c3d",
           "btk_c3dorg_s08_TESTDPI.c3d"});
  compare("btk_c3dorg_s02_pc_real.c3d",
          {"btk_c3dorg_s02_DEC_INT.C3D", "btk_c3dorg_s02_Dec_real.c3d", "btk_c3dorg_s02_pc_int.c3d",
           "btk_c3dorg_s02_sgi_int.c3d", "btk_c3dorg_s02_sgi_real.c3d"});
}

TEST_CASE("hand-decoded coordinates: Intel, DEC and MIPS floats, int16 x scale, metres, analog skipped") {
  ROMFACE_NEEDS_SHARED_DATA(kSet);
  for (const char* file : {"btk_c3dorg_s01_Eb015pr.c3d", "btk_c3dorg_s01_Eb015vr.c3d", "btk_c3dorg_s01_Eb015sr.c3d"}) {
    INFO(file);
    const Take take = load(kSet + file);
    const double* p = at(take, 0, "RFT1");
    CHECK(p[0] == double(248.58334350585938f));
    CHECK(p[1] == double(226.83334350585938f));
    CHECK(p[2] == double(37.41666793823242f));
    const double* q = take.position(100, 5);
    CHECK(q[0] == -64.75);
    CHECK(q[1] == double(431.0833435058594f));
    CHECK(q[2] == 34.75);
  }
  {
    // int16: 2983 x 0.0833333 (POINT:SCALE), and 64 analog words per frame skipped.
    C3dInfo info;
    const Take take = load(kCopies + "pyc3d_my-looped-motion.c3d", {}, &info);
    const double* p = at(take, 0, "RFT1");
    CHECK(p[0] == Approx(2983 * std::fabs(info.point_scale)));
    CHECK(p[0] == Approx(248.5833).epsilon(1e-6));
    CHECK(p[1] == Approx(2722 * std::fabs(info.point_scale)));
    CHECK(p[2] == Approx(449 * std::fabs(info.point_scale)));
    CHECK(info.analog_words_per_frame == 64);
  }
  {
    const Take take = load(kSet + "ktk_kinematics_tennis_serve_nan.c3d");
    CHECK(take.units == LengthUnit::metres);
    const double* p = at(take, 0, "C7");  // "Derrick:C7", the one subject's prefix stripped
    CHECK(p[0] == double(-0.37206408381462097f));
    CHECK(p[1] == double(2.1586902141571045f));
    CHECK(p[2] == double(1.4260714054107666f));
  }
  {
    const Take take = load(kSet + "ezc3d_Qualisys.c3d");  // 690 analog words per frame skipped
    CHECK(take.system == "Qualisys, Qualisys Track Manager 2.17.3720");
    const double* p = at(take, 0, "L_IAS");
    CHECK(p[0] == double(-220.12261962890625f));
    CHECK(p[1] == double(306.4248046875f));
    CHECK(p[2] == double(846.3361206054688f));
  }
  {
    // 112 analog words per frame, where the header says 16: the last frame decodes right.
    const Take take = load(kSet + "btk_c3dorg_s24_MotionMonitorC3D.c3d");
    CHECK(take.marker_names[1] == "M1");  // NUL-padded "M1\0\0"
    CHECK(take.position(0, 1)[0] == double(0.038543954491615295f));
    CHECK(take.position(839, 1)[1] == double(1.1535406112670898f));
    CHECK(take.position(839, 1)[2] == double(-0.05808241292834282f));
    CHECK(missing_point_frames(take) == 0);
  }
}

TEST_CASE("missing points (copy): exact (0,0,0) with a valid residual is missing unless kept") {
  // py-c3d stores sample01's 226 missing point-frames as (0,0,0) with residual 0.
  C3dInfo info;
  const Take looped = load(kCopies + "pyc3d_my-looped-motion.c3d", {}, &info);
  CHECK(info.origin_samples == 452);
  CHECK(missing_point_frames(looped) == 452);
  CHECK(has_warning(looped, "452 point-frame(s) at exactly (0, 0, 0) with a valid residual read as missing"));
  C3dReadOptions keep;
  keep.origin_is_missing = false;
  const Take kept = load(kCopies + "pyc3d_my-looped-motion.c3d", keep, &info);
  CHECK(missing_point_frames(kept) == 0);
  CHECK(has_warning(kept, "kept as data (--keep-origin)"));
}

TEST_CASE("missing points: negative residual, NaN, and exact (0,0,0) with a valid residual") {
  ROMFACE_NEEDS_SHARED_DATA(kSet);
  {
    // Read as missing, py-c3d's (0,0,0) samples match sample01's own missing samples (negative
    // residuals) one for one.
    const Take looped = load(kCopies + "pyc3d_my-looped-motion.c3d");
    const Take sample01 = load(kSet + "btk_c3dorg_s01_Eb015pi.c3d");
    CHECK(missing_point_frames(sample01) == 226);
    for (std::size_t f = 0; f < sample01.frame_count(); ++f)
      for (std::size_t m = 0; m < sample01.marker_count(); ++m)
        REQUIRE(sample01.present(f, m) == looped.present(f, m));
  }
  {
    // Vicon Nexus + pyCGM2: 2,958 point-frames flagged valid hold NaN coordinates.
    const Take take = load(kSet + "c3dorg_s00_Vicon_pyCGM2 lower limb CGM24 Walking01.c3d");
    CHECK(missing_point_frames(take) >= 2958);
    for (double v : take.positions) REQUIRE(!std::isinf(v));
  }
  {
    const Take take = load(kSet + "ktk_kinematics_tennis_serve_nan.c3d");
    CHECK(missing_point_frames(take) == 145);
  }
}

TEST_CASE("subjects: one is stripped, several keep prefixes, --subject keeps one") {
  ROMFACE_NEEDS_SHARED_DATA(kSet);
  {
    C3dInfo info;
    const Take take = load(kSet + "btk_c3dorg_s04_sub_labels.c3d", {}, &info);
    REQUIRE(info.subjects == std::vector<std::string>{"Matt"});
    CHECK(take.find_marker("C7").has_value());
    for (const std::string& name : take.marker_names) CHECK(name.rfind("Matt:", 0) == std::string::npos);
  }
  {
    C3dInfo info;
    const Take both = load(kSet + "ktk_kinematics_tennis_serve_2players.c3d", {}, &info);
    CHECK(info.subjects == std::vector<std::string>{"Derrick", "Viktor"});
    CHECK(both.find_marker("Viktor:C7").has_value());
    C3dReadOptions options;
    options.subject = "Viktor";
    const Take viktor = load(kSet + "ktk_kinematics_tennis_serve_2players.c3d", options);
    CHECK(viktor.marker_count() == 39);
    REQUIRE(viktor.find_marker("C7").has_value());
    const double* a = at(viktor, 10, "C7");
    const double* b = at(both, 10, "Viktor:C7");
    CHECK(a[0] == b[0]);
    CHECK(a[2] == b[2]);
    CHECK_FALSE(has_warning(viktor, "several subjects"));
  }
  {
    C3dReadOptions options;
    options.subject = "daphnee";  // letter case does not matter when nothing matches exactly
    const Take take = load(kSet + "ezc3d_Vicon.c3d", options);
    CHECK(take.marker_count() > 0);
    CHECK(take.marker_count() < 51);
    for (const std::string& name : take.marker_names) CHECK(name.find(':') == std::string::npos);
  }
  {
    C3dReadOptions options;
    options.subject = "Roger";
    Take take;
    TakeError error;
    const std::string path = kSet + "ktk_kinematics_tennis_serve_2players.c3d";
    CHECK_FALSE(romface::tools::load_c3d(path, take, error, options));
    CHECK(error.to_string() ==
          path + ": subject \"Roger\" is not in the file; its subjects are \"Derrick\", \"Viktor\"");
  }
}

TEST_CASE("labels: duplicates made unique, NUL-padded and empty labels, descriptions kept") {
  ROMFACE_NEEDS_SHARED_DATA(kSet);
  {
    const Take take = load(kSet + "ktk_duplicate_labels.c3d");
    CHECK(take.find_marker("TEMPG").has_value());
    CHECK(take.find_marker("TEMPG_2").has_value());
    CHECK(take.find_marker("TEMPG_3").has_value());
    CHECK(take.find_marker("CLAVD_4").has_value());
    std::vector<std::string> sorted = take.marker_names;
    std::sort(sorted.begin(), sorted.end());
    CHECK(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end());
  }
  {
    const Take take = load(kSet + "btk_c3dorg_s01_Eb015pr.c3d");
    REQUIRE(take.marker_descriptions.size() == 26);
    CHECK(take.marker_descriptions[0] == "DIST/LAT FOOT");
  }
  {
    const Take take = load(kSet + "btk_c3dorg_s24_MotionMonitorC3D.c3d");
    CHECK(take.marker_names[0] == "Point1");  // the first label is all NULs
    CHECK(has_warning(take, "1 empty label(s) became \"Point<N>\""));
  }
  {
    const Take take = load(kSet + "btk_badParameterOffset.c3d");
    CHECK(take.marker_names[0] == "Point    1");  // inner spaces kept
    CHECK(take.marker_descriptions.empty());       // DESCRIPTIONS [0, 0]: none
  }
  {
    const Take take = load(kSet + "btk_Gait_MotionAnalysis.c3d");
    REQUIRE(take.marker_descriptions.size() == take.marker_count());
    CHECK(take.marker_descriptions[0] == "R.Shoulder");  // RSHO, described in POINT:DESCRIPTIONS
    CHECK(take.units_text == "mm");  // "mm\0\0"
    CHECK(take.system == "Motion Analysis Corp., EVa RealTime 5.0.0");
  }
}

TEST_CASE("damaged files are refused or read as far as they go, never out of bounds") {
  const std::vector<unsigned char> good = bytes_of(kCopies + "ktk_kinematics_racing_probing_acromion_R.c3d");
  REQUIRE(good.size() == 93888);
  Take take;
  TakeError error;
  // Every truncation: a clean refusal, or the whole frames present with a warning.
  std::size_t read = 0;
  for (std::size_t size = 0; size <= good.size(); size += (size < 2048 ? 1 : 97)) {
    const bool ok = romface::tools::parse_c3d(good.data(), size, "cut.c3d", take, error);
    if (ok) {
      ++read;
      CHECK(take.positions.size() == take.frame_count() * take.marker_count() * 3);
      if (take.frame_count() < 140) CHECK(has_warning(take, "whole frame(s) but the file declares 140"));
    } else {
      CHECK(error.message.size() > 10);
    }
  }
  CHECK(read > 800);
  {
    const bool ok = romface::tools::parse_c3d(good.data(), 2048 + 41 * 16 * 10 + 5, "cut.c3d", take, error);  // data at block 5
    REQUIRE(ok);
    CHECK(take.frame_count() == 10);
  }
  CHECK_FALSE(romface::tools::parse_c3d(good.data(), 100, "short.c3d", take, error));
  CHECK(error.to_string() == "short.c3d: too short for a C3D file (100 bytes; the header alone is 512)");
  std::vector<unsigned char> bad = good;
  bad[1] = 0x51;
  CHECK_FALSE(romface::tools::parse_c3d(bad.data(), bad.size(), "key.c3d", take, error));
  CHECK(error.to_string() == "key.c3d: not a C3D file: byte 2 is 0x51, not the C3D key 0x50");
  bad = good;
  bad[0] = 200;  // parameter block 200: byte 101,888 of a 93,888-byte file
  CHECK_FALSE(romface::tools::parse_c3d(bad.data(), bad.size(), "pointer.c3d", take, error));
  CHECK(error.to_string() ==
        "pointer.c3d: the header's parameter-section pointer (block 200, byte 101888) is outside the file (93888 bytes)");
  bad = good;
  bad[16] = 0xFF;  // data start block 0x00FF = 255
  bad[17] = 0x00;
  CHECK_FALSE(romface::tools::parse_c3d(bad.data(), bad.size(), "data.c3d", take, error));
  CHECK(error.to_string() ==
        "data.c3d: the data section (block 255, byte 130048) starts past the end of the file (93888 bytes)");
  // A TRC is not a C3D.
  const std::string trc = "PathFileType\t4\t(X/Y/Z)\tx.trc\n";
  CHECK_FALSE(romface::tools::parse_c3d(trc.data(), trc.size(), "x.trc", take, error));
  CHECK(error.message == "too short for a C3D file (29 bytes; the header alone is 512)");
}

TEST_CASE("load_take picks the C3D reader by content, whatever the extension") {
  const romface_test::TempDir dir("c3d_real_files");
  const std::string renamed = dir.file("really_a_c3d.trc");
  std::filesystem::copy_file(kCopies + "ktk_kinematics_racing_probing_acromion_R.c3d", renamed,
                             std::filesystem::copy_options::overwrite_existing);
  Take take;
  TakeError error;
  REQUIRE(romface::tools::load_take(renamed, take, error));
  CHECK(take.format == romface::tools::TakeFormat::c3d);
  CHECK(take.frame_count() == 140);
  CHECK(take.marker_count() == 41);
  const std::string junk = dir.file("junk.c3d");
  {
    std::ofstream out(junk, std::ios::binary);
    out << "hello, world\n";
  }
  CHECK_FALSE(romface::tools::load_take(junk, take, error));
  CHECK(error.to_string() == junk + ": not a take: neither C3D (no 0x50 key in byte 2), TRC (no "
                                    "\"PathFileType\" first line) nor .take (no RFTAKE magic); it "
                                    "starts with \"hello, world\\x0a\"");
  const std::string empty = dir.file("empty.c3d");
  { std::ofstream out(empty, std::ios::binary); }
  CHECK_FALSE(romface::tools::load_take(empty, take, error));
  CHECK(error.to_string() == empty + ": empty file (0 bytes): not a take");
}
