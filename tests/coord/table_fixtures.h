// The paper's Tables 1 and 2 as printed, typed in independently of lib/coord, and the
// scripted hysteresis sequence shared by the crisp and fuzzy coordinator tests.
#pragma once

#include <array>
#include <string>

namespace fhc::coord::testing {

// Table 1: e_A, e1, e2 signs ("+", "0", "-") and R1, R2 ("-eA", "eA", "zero").
struct PaperTable1Row {
  const char* e_a;
  const char* e1;
  const char* e2;
  const char* r1;
  const char* r2;
};
inline constexpr std::array<PaperTable1Row, 10> kPaperTable1 = {{
    {"+", "+", "+", "-eA", "zero"},
    {"+", "+", "0", "-eA", "zero"},
    {"+", "-", "-", "zero", "eA"},
    {"+", "0", "-", "zero", "eA"},
    {"-", "+", "+", "zero", "-eA"},
    {"-", "-", "-", "eA", "zero"},
    {"-", "-", "0", "eA", "zero"},
    {"-", "0", "+", "zero", "-eA"},
    {"+", "+", "-", "-eA", "eA"},
    {"-", "-", "+", "eA", "-eA"},
}};

// Table 2: terms; "-" = don't care.
struct PaperTable2Row {
  const char* e_a;
  const char* e1;
  const char* e2;
  const char* r1;
  const char* r2;
};
inline constexpr std::array<PaperTable2Row, 11> kPaperTable2 = {{
    {"P", "P", "P", "N", "Z"},
    {"P", "P", "Z", "N", "Z"},
    {"P", "N", "N", "Z", "P"},
    {"P", "Z", "N", "Z", "P"},
    {"N", "P", "P", "Z", "N"},
    {"N", "N", "N", "P", "Z"},
    {"N", "N", "Z", "P", "Z"},
    {"N", "Z", "P", "Z", "N"},
    {"P", "P", "N", "N", "P"},
    {"N", "N", "P", "P", "N"},
    {"Z", "-", "-", "Z", "Z"},  // printed "Z - - - Z": both outputs Z inside the band
}};

// e_A samples in mm with ε = 3 mm, h = 0.5 (release at 1.5 mm), and the expected switch
// state after each: engage exactly at |e_A| = ε, hold between 1.5 and 3, release exactly at
// 1.5, and the same on the negative side.
inline constexpr std::array<double, 15> kScriptMm = {0.0,   1.0,   2.9,  3.0,   2.0,  1.6, 1.5, 1.4,
                                                     2.999, -2.99, -3.2, -1.51, -1.5, 2.0, 0.0};
inline constexpr std::array<bool, 15> kScriptEngaged = {false, false, false, true,  true,
                                                        true,  false, false, false, false,
                                                        true,  true,  false, false, false};

}  // namespace fhc::coord::testing
