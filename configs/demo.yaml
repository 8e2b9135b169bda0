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
  tokenizers: [tokenizers/cam_tiny.yaml, tokenizers/gaze_tiny.yaml, tokenizers/rgb_tiny.yaml, tokenizers/depth_tiny.yaml]
  tokenizer_steps: [1400, 1400, 220, 220] # ~2 min each on 2 cores (all four train in bf16): 10 min with their evals
  tokenize: tokenize/synth.yaml
  pretrain: pretrain/tiny.yaml
  pretrain_steps: 700                     # x 32 samples of 128 + 128 tokens: 6.5 min (10.4 on a slow day); 1200 fit 12 min but win nothing more (docs/tiny-model-findings.md, "More pretraining steps")
  pretrain_batch: 32
  eval: eval/synth.yaml
  eval_clips: 96                           # every clip of the 48 test rooms below
  tokenizer_eval_clips: 160                # of ~470 validation clips: each tokenizer's quantization error in the report
  tokenizer_train_val_clips: 16            # the end-of-training check (printed only): 160 cost ~15 s of the 10 minutes
  quick: 0.25
  quick_synth_set: [synth.full.recordings=8, synth.nogaze.recordings=3, synth.nodepth.recordings=3, synth.noisy.recordings=2]
  # The benchmark's own rooms: 48 recordings of 4.1 s (two back-to-back clips each; 5 s of walking
  # before the first frame, so that they start mid-motion as the long recordings' clips do), from
  # another seed than the training data. 32 val clips came from a handful of rooms, and a "win" there
  # did not carry over to new rooms (docs/tiny-model-findings.md, "48 new rooms", S31).
  test_synth_set: [seed=7007, synth.warmup_s=5, synth.full.recordings=48, synth.full.seconds=4.1, synth.nogaze.recordings=0, synth.nodepth.recordings=0, synth.noisy.recordings=0]
  quick_test_synth_set: [synth.full.recordings=12]
