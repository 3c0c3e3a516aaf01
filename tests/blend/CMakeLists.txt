prescient_add_test(blend_test SOURCES test_blend.cpp TIMEOUT 60)
