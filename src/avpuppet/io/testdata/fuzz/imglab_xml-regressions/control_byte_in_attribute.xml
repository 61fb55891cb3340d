<?xml version='1.0' encoding='ISO-8859-1'?>
<?xml-stylesheet type='text/xsl' href='image_metadata_stylesheet.xsl'?>
<dataset>
<name>faces</name>
<images>
  <image file='images/a.jpg' width='320' height='240'>
    <box top='80' left='90' width='100' height='110'>
      <part name='00' x='10' y='150'/>
      <part name='01' x='101' y='151'/>
      <part name='02' x='102' y='152'/>
      <part name='03' x='103' y='153'/>
      <part name='04' x='104' y='154'/>
      <part name='05' x='105' y='155'/>
      <part name='06' x='106' y='156'/>
      <part name='07' x='107' y='150'/>
      <part name='08' x='108' y='151'/>
      <part name='09' x='109' y='152'/>
      <part name='10' x='110' y='153'/>
      <part name='11' x='111' y='154'/>
      <part name='12' x='112' y='155'/>
      <part name='13' x='113' y='156'/>
      <part name='14' x='114' y='150'/>
      <part name='15' x='115' y='151'/>
      <part name='16' x='116' y='152'/>
      <part name='17' x='117' y='153'/>
     me='53' x='153' y='154'/>
      <part name='54' x='154' y='155'/>
      <part name='55' x='155' y='156'/>
      <part name='56' x='156' y='150'/>
      <part name='57' x='157' y='151'/>
      <part name='58' x='158' y='152'/>
      <part name='59' x='159' y='153'/>
      <part name='60' x='160' y='154'/>
      <part name='61' x='161' y='155'/>
      <part name='62' x='162' y='156'/>
      <part name='63' x='163' y='150'/>
      <part name='64' x='164' y='151'/>
      <part name='65' x='165' y='152'/>
      <part name='66' x='166' y='153'/>
      <part name='67' x='167' y='154'/>
    </box>
    <box top='10' left='10' width='20' height='20' ignore='1'/>
  </image>
  <image file='b.png'>
  </image>
</images>
</dataset>
