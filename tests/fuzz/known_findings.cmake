# Findings of issue 13 that today's code still has. The fuzz targets steer
# clear of a listed finding's inputs (see fuzz_common.hpp, masked()), so the
# CI fuzz stage looks for new bugs, and the corpus regression tests pass.
#
# THE FIX OF A FINDING REMOVES ITS LINE HERE. From then on the fuzzers and the
# corpus tests exercise it unmasked, including its reproducers
# corpus/<target>/repro-<F>-*. In sanitizer builds (PRESCIENT_SANITIZE or
# PRESCIENT_FUZZ) the test fuzz_known_<F> runs the reproducers unmasked and
# fails as soon as they stop failing: the reminder to remove the line.
set(PRESCIENT_FUZZ_KNOWN_FINDINGS
  F1   # controller: robot clock jump > 2^31 ticks while predicting (int cast, col(i-1) out of bounds)
  F2   # receiver: now - operator_time overflows for a timestamp of INT64_MIN
  F3   # IK: projectFeet moves the legs after the QP: command step above the velocity limit
  F7   # COLLADA: <instance_node> cycles and 20,000 nested <node>s overflow the stack
  F9   # robot generator: names with '"' are pasted into the header unescaped
  F10  # (vertices overflowing to inf reach the emitter, whose error names no file)
  F11  # QPS: dense n x n matrices for any column count (60,000 columns: 28.8 GB)
  F12  # decoder: reserved bytes ignored, longer datagrams accepted
  F13  # spec: sample_rate_hz 1e300 (float -> int UB), 'set int'
  # Found by these fuzzers (not in issue 13):
  N1   # training readDemo: a header row with fewer names than the data's columns is accepted (corpus/training_csv/repro-N1-*)
  N2   # buildRobot: the error quotes urdfdom's messages with the input's newlines: not one line (corpus/urdf/repro-N2-*)
)
