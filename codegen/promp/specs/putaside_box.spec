# ProMPs of the PutasideBox demonstrations (shared/demos/PutasideBox, Xsens MVN).
# Regenerate: prescient-codegen promp --spec codegen/promp/specs/putaside_box.spec \
#               --data-root ../shared/demos/PutasideBox --out generated/prescient/putaside_box
set putaside_box
# pN.csv carries no sample rate. 60 Hz: the right hand travels ~1.3 m in ~250
# rows with peaks of 12-18 mm/row, i.e. 0.7-1.1 m/s and a 3.4-5.5 s motion at
# 60 Hz (plausible for bending to put a box aside); 240 Hz would mean a 1 s
# motion at 3-4 m/s.
sample_rate_hz 60
basis 20
basis_width default
ridge 1e-12
cov_floor 1e-6
std_samples 101
max_observations 90
horizon 100
onset_speed 0.1
# Segment positions (m, world frame): RightHand = segment 10, LeftHand = 14.
trajectory right_hand_x 70 m
trajectory right_hand_y 71 m
trajectory right_hand_z 72 m
trajectory left_hand_x 98 m
trajectory left_hand_y 99 m
trajectory left_hand_z 100 m
hand right_hand_x right_hand_y right_hand_z
hand left_hand_x left_hand_y left_hand_z
task putaside_box p1.csv p2.csv p3.csv p4.csv p5.csv p6.csv p7.csv p8.csv p9.csv p10.csv
