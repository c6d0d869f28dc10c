target_sources(switchdyn PRIVATE
  csv.cc
  pendulum.cc
  switching_oscillator.cc
  switching_linear.cc
  text_scan.cc
  frame_labels.cc
  bvh.cc
  asf_amc.cc
  c3d.cc
  npy.cc
  preprocess.cc
  motion_file.cc
  hide.cc
  bvh_writer.cc
  output_folder.cc)
