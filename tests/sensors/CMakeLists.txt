parasim_add_test(sensors_test SOURCES sensors_test.cc LIBS parasim_sensors)
