# Host builds of the firmware (tests, fuzzing) and the Cortex-M4 compile check.
#   make host       build/host/sculptor-fw          the firmware on a pty
#   make asan       build/asan/sculptor-fw           same, -fsanitize=address,undefined
#   make tools      build/host/fw-vectors, build/host/fw-limiter, build/asan/fw-fuzz, build/asan/fw-soak
#   make arm-check  compile core/ and teensy/ with arm-none-eabi-g++ -mcpu=cortex-m4 -mthumb
#   make sketch     build/sketch/sculptor/, an Arduino sketch for Teensyduino or arduino-cli
# BUILD=dir puts the build elsewhere (tests use a temporary directory).

BUILD ?= build
CXX ?= g++
ARM_CXX ?= arm-none-eabi-g++
CXXFLAGS_COMMON := -std=c++17 -Wall -Wextra -Wpedantic -Werror -Wshadow -Wconversion -Wno-sign-conversion
HOST_FLAGS := $(CXXFLAGS_COMMON) -O2 -g -pthread
ASAN_FLAGS := $(CXXFLAGS_COMMON) -O1 -g -pthread -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
ARM_FLAGS := $(CXXFLAGS_COMMON) -mcpu=cortex-m4 -mthumb -Os -ffunction-sections -fdata-sections \
	-fno-exceptions -fno-rtti -ffreestanding -DARDUINO=10800 -DTEENSYDUINO=159 -D__MK20DX256__ -Iarm-check

CORE := $(wildcard core/*.cpp)
HOST := $(wildcard host/*.cpp)
TEENSY := $(wildcard teensy/*.cpp)
HEADERS := $(wildcard core/*.h host/*.h teensy/*.h tools/*.h arm-check/*.h arm-check/avr/*.h)

.PHONY: all host asan tools arm-check sketch clean
all: host asan tools

host: $(BUILD)/host/sculptor-fw
asan: $(BUILD)/asan/sculptor-fw
tools: $(BUILD)/host/fw-vectors $(BUILD)/host/fw-limiter $(BUILD)/asan/fw-fuzz $(BUILD)/asan/fw-soak $(BUILD)/host/fw-soak

$(BUILD)/host/sculptor-fw: $(CORE) $(HOST) $(HEADERS)
	@mkdir -p $(@D)
	$(CXX) $(HOST_FLAGS) -o $@ $(CORE) $(HOST)

$(BUILD)/asan/sculptor-fw: $(CORE) $(HOST) $(HEADERS)
	@mkdir -p $(@D)
	$(CXX) $(ASAN_FLAGS) -o $@ $(CORE) $(HOST)

$(BUILD)/host/fw-vectors: $(CORE) tools/vectors.cpp $(HEADERS)
	@mkdir -p $(@D)
	$(CXX) $(HOST_FLAGS) -o $@ $(CORE) tools/vectors.cpp

$(BUILD)/host/fw-limiter: core/sma_limiter.cpp tools/limiter.cpp $(HEADERS)
	@mkdir -p $(@D)
	$(CXX) $(HOST_FLAGS) -o $@ core/sma_limiter.cpp tools/limiter.cpp

$(BUILD)/asan/fw-fuzz: $(CORE) tools/fuzz.cpp tools/memory_hal.h $(HEADERS)
	@mkdir -p $(@D)
	$(CXX) $(ASAN_FLAGS) -o $@ $(CORE) tools/fuzz.cpp

$(BUILD)/asan/fw-soak: $(CORE) tools/soak.cpp tools/memory_hal.h $(HEADERS)
	@mkdir -p $(@D)
	$(CXX) $(ASAN_FLAGS) -o $@ $(CORE) tools/soak.cpp

$(BUILD)/host/fw-soak: $(CORE) tools/soak.cpp tools/memory_hal.h $(HEADERS)
	@mkdir -p $(@D)
	$(CXX) $(HOST_FLAGS) -o $@ $(CORE) tools/soak.cpp

arm-check: $(CORE) $(TEENSY) $(HEADERS)
	@mkdir -p $(BUILD)/arm $(BUILD)/arm-oe
	@for f in $(CORE) $(TEENSY); do \
		echo "$(ARM_CXX) -c $$f"; \
		$(ARM_CXX) $(ARM_FLAGS) -c $$f -o $(BUILD)/arm/$$(basename $$f .cpp).o || exit 1; \
	done
	@for f in $(TEENSY); do \
		echo "$(ARM_CXX) -DSCULPTOR_PCA_OE_PIN=2 -c $$f"; \
		$(ARM_CXX) $(ARM_FLAGS) -DSCULPTOR_PCA_OE_PIN=2 -c $$f -o $(BUILD)/arm-oe/$$(basename $$f .cpp).o || exit 1; \
	done
	@arm-none-eabi-size $(BUILD)/arm/*.o | tail -n +1

sketch:
	@rm -rf $(BUILD)/sketch/sculptor
	@mkdir -p $(BUILD)/sketch/sculptor/src/core $(BUILD)/sketch/sculptor/src/teensy
	cp teensy/sculptor.ino $(BUILD)/sketch/sculptor/
	cp core/*.h core/*.cpp $(BUILD)/sketch/sculptor/src/core/
	cp teensy/*.h teensy/*.cpp $(BUILD)/sketch/sculptor/src/teensy/

clean:
	rm -rf $(BUILD)
