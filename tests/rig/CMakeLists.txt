# Tests of rig/ (emalive_add_test calls).
