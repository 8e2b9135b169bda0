# `egom2p demo`: the whole pipeline on the embedded synthetic data (README quick start).
#   egom2p demo                 # ~30 min on 2 cores
#   egom2p demo --quick         # ~10 min: a quarter of every step budget, fewer recordings (into <out>_quick)
# Config paths are relative to this file's folder. Stages already done with the same command line
# and configs are reused; a stage whose command line or config changed starts from scratch, with
# every stage that reads its outputs.
base: default.yaml
out: runs/demo
demo:
  synth: synth/default.yaml
  curate: curate/synth.yaml
  # The training recordings: 350 rooms of 10 s (synth/default.yaml has 46 of 30-40 s). rgb->gaze
  # is read only from some 300 rooms of gaze (docs/tiny-model-findings.md, S14, S34); at the same
  # 2 h of footage, short recordings give the rooms. 5950 clips; synth + curate ~1.9 min.
  synth_set: [synth.full.recordings=240, synth.full.seconds=10, synth.nogaze.recordings=40, synth.nogaze.seconds=10,
              synth.nodepth.recordings=40, synth.nodepth.seconds=10, synth.noisy.recordings=30, synth.noisy.seconds=10]
  # The camera's tokens code its motion (cam_tiny_motion.yaml, S35): with pose tokens on these
  # rooms rgb->cam lost to the unconditional model (S34).
  tokenizers: [tokenizers/rgb_tiny.yaml, tokenizers/depth_tiny.yaml, tokenizers/gaze_tiny.yaml, tokenizers/cam_tiny_motion.yaml]
  tokenizer_steps: [440, 220, 1400, 1400]
  tokenize: tokenize/synth.yaml
  pretrain: pretrain/demo.yaml            # tiny.yaml with the gaze levers
  pretrain_steps: 1300                    # x 32 samples of 128 + 128 tokens: 11.5 min on a quiet machine (14-19 on a slow day); gaze is read only towards the end (S34)
  pretrain_batch: 32
  eval: eval/synth.yaml
  predict_tasks: [rgb->cam, rgb->gaze, rgb->depth, depth->rgb]
  eval_clips: 96                           # every clip of the 48 test rooms below
  tokenizer_eval_clips: 160                # of ~470 validation clips: each tokenizer's quantization error in the report
  tokenizer_train_val_clips: 16            # the end-of-training check (printed only): 160 cost ~15 s of the 10 minutes
  quick: 0.25
  quick_synth_set: [synth.full.recordings=32, synth.nogaze.recordings=9, synth.nodepth.recordings=9, synth.noisy.recordings=6]
  # The benchmark's own rooms: 48 recordings of 4.1 s (two back-to-back clips each; 5 s of walking
  # before the first frame, so that they start mid-motion as the long recordings' clips do), from
  # another seed than the training data. 32 val clips came from a handful of rooms, and a "win" there
  # did not carry over to new rooms (docs/tiny-model-findings.md, "48 new rooms", S31).
  test_synth_set: [seed=7007, synth.warmup_s=5, synth.full.recordings=48, synth.full.seconds=4.1, synth.nogaze.recordings=0, synth.nodepth.recordings=0, synth.noisy.recordings=0]
  quick_test_synth_set: [synth.full.recordings=12]
