# The pipeline's stages as a library under the commands: benchmark evaluation, pretraining setup
# and validation, the pretrained model and tokenizers of a run, the official checkpoints' import
# and export, the demo's report, the benchmarks' sources. app/ parses options and calls these.
egom2p_add_library(NAME pipeline TORCH_PCH UNITY 7
  SRCS
    bench_predict.cpp
    bench_sources.cpp
    bench_tokens.cpp
    bench_tokenizer.cpp
    bench_train.cpp
    bench_video_tokenizer.cpp
    clip_metrics.cpp
    demo_report.cpp
    demo_run.cpp
    demo_stages.cpp
    eval_benchmark.cpp
    eval_config.cpp
    eval_results.cpp
    official_cosmos_run.cpp
    official_egom2p_run.cpp
    official_tokenizer_run.cpp
    panel_video.cpp
    pretrain_run.cpp
    pretrain_setup.cpp
    predict_run.cpp
    reconstruct_run.cpp
    pretrained_model.cpp
    tokenize_stage.cpp
    tokenizer_run.cpp
    tokenizer_reconstructions.cpp
    tokenizer_setup.cpp
  LINK egom2p_framework egom2p_models egom2p_data torch
  PRIVATE_LINK yaml-cpp)
