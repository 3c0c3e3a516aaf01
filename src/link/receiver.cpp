#include "prescient/link/receiver.hpp"

namespace prescient::link {

const char* toString(InitStatus s) noexcept {
  switch (s) {
    case InitStatus::kOk: return "ok";
    case InitStatus::kNoKey: return "no valid link key";
    case InitStatus::kInvalidSettings: return "invalid receiver settings";
    case InitStatus::kCryptoInitFailed: return "sodium_init failed";
  }
  return "?";
}

const char* toString(ReceiveStatus s) noexcept {
  switch (s) {
    case ReceiveStatus::kAccepted: return "accepted";
    case ReceiveStatus::kLate: return "late (queued for drainLate)";
    case ReceiveStatus::kSuspect: return "suspect (held aside)";
    case ReceiveStatus::kUndecodable: return "undecodable";
    case ReceiveStatus::kUnauthentic: return "unauthentic (bad MAC)";
    case ReceiveStatus::kStale: return "stale";
    case ReceiveStatus::kDuplicate: return "duplicate";
    case ReceiveStatus::kReplayed: return "replayed";
    case ReceiveStatus::kFuture: return "from the future";
    case ReceiveStatus::kNotInitialised: return "receiver not initialised";
  }
  return "?";
}

}  // namespace prescient::link
