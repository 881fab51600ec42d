" mgr: a making-grammar language.
autocmd BufRead,BufNewFile *.mgr setfiletype mgr
