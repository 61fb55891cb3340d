<?xml version='1.0' encoding='ISO-8859-1'?>
<?xml-stylesheet type='text/xsl' href='image_metadata_stylesheet.xsl'?>
<dataset>
<name>faces</name>
<images>
  <image file='images/a.jpg' width='320' height='240'>
    <box top='80' left='90' width='100' height='110'>
      <part name='00' x='100' y='150'/>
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
      <part name='18' x='118' y='154'/>
      <part name='19' x='119' y='155'/>
      <part name='20' x='120' y='156'/>
      <part name='21' x='121' y='150'/>
      <part name='22' x='122' y='151'/>
      <part name='23' x='123' y='152'/>
      <part name='24' x='124' y='153'/>
      <part name='25' x='125' y='154'/>
      <part name='26' x='126' y='155'/>
      <part name='27' x='127' y='156'/>
      <part name='28' x='128' y='150'/>
      <part name='29' x='129' y='151'/>
      <part name='30' x='130' y='152'/>
      <part name='31' x='131' y='153'/>
      <part name='32' x='132' y='154'/>
      <part name='33' x='133' y='155'/>
      <part name='34' x='134' y='156'/>
      <part name='35' x='135' y='150'/>
      <part name='36' x='136' y='151'/>
      <part name='37' x='137' y='152'/>
      <part name='38' x='138' y='153'/>
      <part name='39' x='139' y='154'/>
      <part name='40' x='140' y='155'/>
      <part name='41' x='141' y='156'/>
      <part name='42' x='142' y='150'/>
      <part name='43' x='143' y='151'/>
      <part name='44' x='144' y='152'/>
      <part name='45' x='145' y='153'/>
      <part name='46' x='146' y='154'/>
      <part name='47' x='147' y='155'/>
      <part name='48' x='148' y='156'/>
      <part name='49' x='149' y='150'/>
      <part name='50' x='150' y='151'/>
      <part name='51' x='151' y='152'/>
      <part name='52' x='152' y='153'/>
      <part name='53' x='153' y='154'/>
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
