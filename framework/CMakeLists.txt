# c10d's Gloo process group (framework/distributed.cpp) inlines some of Gloo's own code.
find_library(EGOM2P_GLOO_LIB gloo REQUIRED)
# Zip archives (.pth, .npz) inflate through zlib.
find_package(ZLIB REQUIRED)

egom2p_add_library(NAME framework UNITY 10
  SRCS
    atomic_write.cpp
    autocast_scope.cpp
    clip_dataset.cpp
    clip_signal.cpp
    clip_store.cpp
    collectives.cpp
    config.cpp
    config_node.cpp
    config_reader.cpp
    config_visitor.cpp
    config_writer.cpp
    crc32c.cpp
    distributed.cpp
    dirichlet_sampler.cpp
    error.cpp
    file_read.cpp
    geometry.cpp
    gradient_reducer.cpp
    interfaces.cpp
    log.cpp
    mapped_file.cpp
    lr_schedule.cpp
    modality.cpp
    recording.cpp
    npy_file.cpp
    pickle.cpp
    pickle_reader.cpp
    pickle_writer.cpp
    module_io.cpp
    parallel.cpp
    plugin_loader.cpp
    progress_bar.cpp
    registry.cpp
    runtime.cpp
    runtime_bench.cpp
    sample_stream.cpp
    size_literal.cpp
    stream_csv.cpp
    tensorboard.cpp
    text_util.cpp
    tokenize_run.cpp
    token_baselines.cpp
    paired_difference.cpp
    token_database.cpp
    token_database_writer.cpp
    token_index.cpp
    token_manifest.cpp
    token_shard.cpp
    torch_file.cpp
    torchscript_archive.cpp
    train_log.cpp
    trainer.cpp
    zip_archive.cpp
  LINK torch fmt::fmt Eigen3::Eigen
  PRIVATE_LINK ZLIB::ZLIB yaml-cpp ${EGOM2P_GLOO_LIB} ${CMAKE_DL_LIBS})
