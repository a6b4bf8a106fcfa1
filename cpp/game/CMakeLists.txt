baxter_add_library(baxter_game DEPENDS Threads::Threads)
