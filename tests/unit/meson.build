# tests/unit/<folder>: each src/ folder's library on its own, no GStreamer;
# test <name> of a folder is <folder>/<name>_test.cpp.
foreach folder : ['geometry', 'features', 'motion', 'region', 'gain', 'pose', 'spidar', 'synth',
                  'overlay', 'evdev', 'audio', 'hjif']
  subdir(folder)
endforeach
