// sculptor firmware for Teensy 3.x. The code lives in src/ (copied there by
// `make sketch`); setup() and loop() are in src/teensy/main_teensy.cpp.
// Build with Tools > USB Type: Serial. See docs/firmware.md.
