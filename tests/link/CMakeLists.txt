prescient_add_test(link_test SOURCES link_test.cpp)
