# Bus interfaces and sensor drivers written only against them. Builds for host and target.
tn_add_pure_library(tn_drivers ${CMAKE_CURRENT_SOURCE_DIR} DEPS tn_math SOURCES
  adc101s021/adc101s021.cpp bitbang/sensirion_two_wire.cpp bitbang/three_wire.cpp common/sensor_health.cpp
  ds1620/ds1620.cpp eeprom24/eeprom24.cpp gps/gps.cpp h48c/h48c.cpp h48c/h48c_spi.cpp hmc5883l/hmc5883l.cpp lisy300al/lisy300al.cpp
  mcp3204/mcp3204.cpp mpxv7002dp/mpxv7002dp.cpp nmea/nmea.cpp recording/crc32.cpp recording/format.cpp
  scp1000/scp1000.cpp sht11/sht11.cpp)
# -Os on the board for the drivers off the 200 Hz path (GPS and NMEA, magnetometer, air data, temperature,
# humidity, EEPROM); the array, the gyros and their buses (h48c, mcp3204, lisy300al, adc101s021, three_wire),
# the sensor health checks and the recording format keep -O2.
tn_size_optimized(tn_drivers bitbang/sensirion_two_wire.cpp ds1620/ds1620.cpp eeprom24/eeprom24.cpp gps/gps.cpp
  hmc5883l/hmc5883l.cpp mpxv7002dp/mpxv7002dp.cpp nmea/nmea.cpp scp1000/scp1000.cpp sht11/sht11.cpp)
