<?xml version="1.0" encoding="UTF-8"?>
<pnml><net id="hostile" type="http://www.pnml.org/version-2009/grammar/ptnet"><page id="g">
<place id="p0"><initialMarking><text>1</text></initialMarking></place><place id="p1"/><place id="done"/>
<transition id="t0"/><transition id="t1"/>
<arc id="a0" source="p0" target="t0"/><arc id="a1" source="t0" target="p1"/><arc id="a2" source="p1" target="t1"/><arc id="a3" source="t1" target="done"/>
</page></net></pnml>
