// Control surface of the fake ADLINK D2K-DASK library (fake_d2k.cpp), built as a shared
// library that exports the D2K functions the d2k backend resolves with dlsym. The fake
// emulates a card whose native AI code differs from fhc's count convention (16-bit two's
// complement for bipolar ranges, 16-bit straight binary for unipolar ones), so a backend
// that passed raw codes through as counts would fail the tests. It never allocates.
#pragma once

extern "C" {

enum FakeD2kOp : int {
  kFakeRegister = 1,
  kFakeRelease,
  kFakeAiChConfig,
  kFakeAiRead,
  kFakeAiVoltScale,
  kFakeAoChConfig,
  kFakeAoWrite,
};

struct FakeD2kCall {
  int op;
  int card;
  int channel;
  int arg1;      // AI: AdRange_RefGnd; AO config: polarity
  int arg2;      // AO config: internal (0) / external (1) reference
  double value;  // AO config: reference volts; AO write: volts
};

void FakeD2k_Reset();
/// What D2K_Register_Card returns next: a card id (>= 0) or a D2K error (< 0).
void FakeD2k_SetRegisterResult(short result);
/// The voltage present at AI channel `channel` [V].
void FakeD2k_SetAiVolts(int channel, double volts);
/// The next D2K_AI_ReadChannel returns `code` (< 0) instead of reading.
void FakeD2k_FailNextAiRead(short code);
/// Every D2K_AO_VWriteChannel on `channel` returns `code` (< 0) from now on; 0 clears.
void FakeD2k_FailAoWrites(int channel, short code);
/// D2K_AI_CH_Config on `channel` returns `code` (< 0) from now on.
void FakeD2k_FailAiChConfig(int channel, short code);

int FakeD2k_CallCount();
FakeD2kCall FakeD2k_Call(int index);
/// Cards registered and not yet released.
int FakeD2k_RegisteredCards();
/// Last voltage written to AO channel `channel` (NaN before any write) and the write count.
double FakeD2k_AoVolts(int channel);
int FakeD2k_AoWriteCount(int channel);

}  // extern "C"
