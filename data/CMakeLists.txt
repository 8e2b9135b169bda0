egom2p_add_library(NAME data
  SRCS
    text_table.cpp
  LINK egom2p_framework)
