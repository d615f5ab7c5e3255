name: fuzz-minimal
run:
  duration_s: 10
