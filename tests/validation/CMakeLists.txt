# Verification against published check cases (docs/validation.md).
parasim_add_test(nesc_checkcases_test SOURCES nesc_checkcases_test.cc LIBS parasim_sim parasim_mission)
