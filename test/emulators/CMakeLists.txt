# Tests for emulators; one samara_add_test() per unit.
