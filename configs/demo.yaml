# `egom2p demo`: the whole pipeline on the embedded synthetic data (README, Quick start).
#   egom2p demo                 # about 26 min on 2 cores
#   egom2p demo --quick         # about 7.5 min: a quarter of every step budget, fewer recordings (into <out>_quick)
# Config paths are relative to this file's folder. Stages already done with the same command line
# and configs are reused; a stage whose command line or config changed starts from scratch, with
# every stage that reads its outputs.
base: default.yaml
out: runs/demo
demo:
  synth: synth/default.yaml
  curate: curate/synth.yaml
  # The training recordings: 350 rooms of 10 s, 5950 clips (rgb->gaze needs many rooms: docs/results.md).
  synth_set: [synth.full.recordings=240, synth.full.seconds=10, synth.nogaze.recordings=40, synth.nogaze.seconds=10,
              synth.nodepth.recordings=40, synth.nodepth.seconds=10, synth.noisy.recordings=30, synth.noisy.seconds=10]
  # One tokenizer config per modality, in the token database's order; the camera's tokens code its motion.
  tokenizers: [tokenizers/rgb_tiny.yaml, tokenizers/depth_tiny.yaml, tokenizers/gaze_tiny.yaml, tokenizers/cam_tiny_motion.yaml]
  tokenizer_steps: [440, 220, 1400, 1400]
  tokenize: tokenize/synth.yaml
  pretrain: pretrain/demo.yaml            # tiny.yaml with the gaze levers
  pretrain_steps: 1300                    # x 32 samples of 128 + 128 tokens
  pretrain_batch: 32
  eval: eval/synth.yaml
  predict_tasks: [rgb->cam, rgb->gaze, rgb->depth, depth->rgb]  # predicted on one clip, pictured in the report
  eval_clips: 96                           # every clip of the 48 test rooms below
  tokenizer_eval_clips: 160                # of ~470 validation clips: each tokenizer's quantization error in the report
  tokenizer_train_val_clips: 16            # the end-of-training check (printed only)
  quick: 0.25
  quick_synth_set: [synth.full.recordings=32, synth.nogaze.recordings=9, synth.nodepth.recordings=9, synth.noisy.recordings=6]
  # The benchmark's own rooms: 48 recordings of 4.1 s from another seed (two back-to-back clips each,
  # starting mid-walk), so that its clips are many rooms the training data does not have.
  test_synth_set: [seed=7007, synth.warmup_s=5, synth.full.recordings=48, synth.full.seconds=4.1, synth.nogaze.recordings=0, synth.nodepth.recordings=0, synth.noisy.recordings=0]
  quick_test_synth_set: [synth.full.recordings=12]
