" Vim syntax for Rayshade 4.0 scenes: the colouring before raykit's
" semantic tokens arrive (and without the language server).
if exists("b:current_syntax")
  finish
endif

syntax keyword rayshadeObject sphere box plane disc cylinder cone torus triangle triangleuv polygon poly blob heightfield list grid union intersect difference end name object
syntax keyword rayshadeLight light ambient point directional extended spot area noshadow
syntax keyword rayshadeSurface surface applysurf cursurf diffuse specular body specpow reflect reflective transp transparent index extinct translu translucency
syntax keyword rayshadeTransform translate scale rotate transform texture
syntax keyword rayshadeKeyword eyep lookp up fov aperture focaldist eyesep screen resolution window crop report verbose quiet maxdepth sample jitter nojitter filter gauss contrast cutoff background shadowtransp outfile frames starttime shutter framelength print define atmosphere mist fog fogdeck checker blotch bump marble fbm fbmbump wood gloss cloud sky stripe windy mount image component range smooth textsurf tile map uv spherical cylindrical planar
syntax keyword rayshadeBuiltin pi dtor rtod time frame sin cos tan asin acos atan sqrt hypot linear
syntax match rayshadeNumber "\v<\d+(\.\d*)?([eE][+-]?\d+)?>|\.\d+([eE][+-]?\d+)?"
syntax region rayshadeComment start="/\*" end="\*/" contains=@Spell
syntax match rayshadePreProc "^\s*#.*$"
" Names may hold `-` and `.`: `s-1` and `red.2` are single words.
setlocal iskeyword=@,48-57,_,-,.

highlight default link rayshadeObject Structure
highlight default link rayshadeLight Special
highlight default link rayshadeSurface Type
highlight default link rayshadeTransform Function
highlight default link rayshadeKeyword Keyword
highlight default link rayshadeBuiltin Constant
highlight default link rayshadeNumber Number
highlight default link rayshadeComment Comment
highlight default link rayshadePreProc PreProc

let b:current_syntax = "rayshade"
