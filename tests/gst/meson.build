# tests/gst
