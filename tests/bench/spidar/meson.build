# tests/bench/spidar
