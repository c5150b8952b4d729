# Tests of linux_side/config: the one YAML reader (unit).
reflex_test(NAME config_yaml_reader_test SOURCES yaml_reader_test.cpp LIBS reflex_config LABELS unit TIMEOUT 30)
