# Tests of server/core (model, simulator, solver, head correction).
emalive_add_test(core_model_test SOURCES ag500_model_test.cpp LIBS emalive_core)
