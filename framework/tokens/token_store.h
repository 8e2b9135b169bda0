#pragma once
// The token database (design.md §6; the layout is in framework/tokens/token_manifest.h): its manifest,
// chunk indexes, shards, writer and reader, one header each; this one includes them all.

#include "framework/tokens/token_database.h"
#include "framework/tokens/token_database_writer.h"
#include "framework/tokens/token_index.h"
#include "framework/tokens/token_manifest.h"
#include "framework/tokens/token_shard.h"
