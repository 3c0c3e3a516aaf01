#pragma once
// Status codes and modes of the ProMP prediction engine.
#include <cstdint>

namespace prescient::promp {

/// Result of every engine call that can fail. Nothing throws.
enum class Status : std::uint8_t {
  kOk = 0,
  kNotInitialised,     ///< init() was not called or failed
  kInvalidArgument,    ///< a setting or a table value is out of range
  kRejectedNonFinite,  ///< NaN/inf in the observation: counted, never conditioned
  kIgnoredStale,       ///< time stamp not newer than the last accepted one: counted, ignored
};

/// State machine of one motion: idle -> recognising -> predicting -> (delayed) -> idle.
enum class Mode : std::uint8_t {
  kIdle = 0,     ///< no motion: the delayed reference is the command
  kRecognising,  ///< motion started, observations collected for S17/S18
  kPredicting,   ///< task recognised, ProMP conditioned (S19-S23), anticipating (S24-S26)
  kDelayed,      ///< fallen back (S29) or no task close enough: delayed until the next motion
};

/// Short name of a status, for logs.
const char* toString(Status s) noexcept;
/// Short name of a mode, for logs.
const char* toString(Mode m) noexcept;

}  // namespace prescient::promp
