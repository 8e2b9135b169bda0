# Curate TUM RGB-D sequences (rgb.txt, depth.txt, groundtruth.txt; any may be missing):
#   egom2p curate --config configs/curate/tum_rgbd.yaml --set curate.input=path/to/tum
# Depth is Kinect v1: holes are filled and the depth denoised (modalities.depth.curate.depth_filter).
base: generic.yaml
curate:
  adapter: tum_rgbd
  dataset: tum_rgbd
modalities:
  cam:
    max_gap_s: 0.2   # the mocap ground truth has gaps of ~0.1 s
  depth:
    curate:
      depth_filter:
        closing_kernel: 5
        max_hole_px: 400
        median_kernel: 5
        bilateral_sigma_m: 0.05
