" Headless check of the vim syntax: `vim -Es -N -u NONE -i NONE -S editors/test/vim-syntax.vim
" -- OUT FILE...` from the repository's root writes to OUT one line per character whose syntax
" group is an error group (mgrBadUnit, mgrBadEscape, mgrError), as FILE:LINE:COL: GROUP TEXT.
set nocompatible
let &runtimepath = getcwd() . '/editors/vim,' . &runtimepath
syntax on
let s:out = argv(0)
let s:found = []
for s:f in argv()[1:]
  execute 'silent edit ' . fnameescape(s:f)
  set filetype=mgr
  syntax sync fromstart
  for s:l in range(1, line('$'))
    let s:text = getline(s:l)
    for s:c in range(1, strlen(s:text))
      let s:name = synIDattr(synID(s:l, s:c, 1), 'name')
      if s:name =~# '^mgr\(BadUnit\|BadEscape\|Error\)$'
        call add(s:found, s:f . ':' . s:l . ':' . s:c . ': ' . s:name . ' ' . s:text[s:c - 1])
      endif
    endfor
  endfor
endfor
call writefile(s:found, s:out)
qall!
