# Curate Project Aria MPS outputs (closed-loop trajectory + eye gaze; no video):
#   egom2p curate --config configs/curate/aria_mps.yaml --set curate.input=path/to/mps
# Each recording folder holds the MPS slam/ and eye_gaze/ outputs (or the files themselves)
# and the Aria CAD table cad_extrinsics_T_cpf_sensor*.csv that locates the CPF.
base: generic.yaml
curate:
  adapter: aria_mps
  dataset: aria
modalities:
  gaze:
    max_gap_s: 0.15  # MPS general eye gaze is 10 Hz
