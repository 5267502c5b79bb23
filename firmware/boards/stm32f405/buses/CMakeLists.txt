# STM32F405 implementations of the drivers/bus interfaces: GPIO pins (bit-banged 2-wire/3-wire buses, chip
# selects), SPI, I2C and ADC. Target only; add_subdirectory() from firmware/CMakeLists.txt links tn_board_buses.
add_library(tn_board_buses STATIC board_sensors.cpp stm32_adc.cpp stm32_gpio_pin.cpp stm32_i2c.cpp stm32_spi.cpp)
target_link_libraries(tn_board_buses PUBLIC tn_drivers tn_board_root PRIVATE tn_warnings)
# -Os: the I2C bus carries the magnetometer (50 Hz) and the EEPROM, and waits on the bus, not on the CPU.
tn_size_optimized(tn_board_buses stm32_i2c.cpp)
