# qp: solver tests (random KKT + oracles, degeneracy, infeasibility, warm start, allocations)
prescient_add_test(qp_random_test SOURCES test_qp_random.cpp LABELS qp)
