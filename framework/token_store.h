#pragma once
// The token database (design.md §6; the layout is in framework/token_manifest.h): its manifest,
// chunk indexes, shards, writer and reader, one header each; this one includes them all.

#include "framework/token_database.h"
#include "framework/token_database_writer.h"
#include "framework/token_index.h"
#include "framework/token_manifest.h"
#include "framework/token_shard.h"
